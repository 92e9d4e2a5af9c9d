#include "edgestamp/sim/motion_profile.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace edgestamp::sim {

SineProfile::SineProfile(double amplitude_rad, double frequency_hz, double offset_rad)
    : amplitude_rad_(amplitude_rad),
      omega_rad_s_(2.0 * std::numbers::pi * frequency_hz),
      offset_rad_(offset_rad) {}

MotionState SineProfile::at(double t_s) const {
  const double s = std::sin(omega_rad_s_ * t_s);
  const double c = std::cos(omega_rad_s_ * t_s);
  return {offset_rad_ + amplitude_rad_ * s, amplitude_rad_ * omega_rad_s_ * c,
          -amplitude_rad_ * omega_rad_s_ * omega_rad_s_ * s};
}

PolynomialProfile::PolynomialProfile(std::vector<double> coefficients)
    : coefficients_(std::move(coefficients)) {}

MotionState PolynomialProfile::at(double t_s) const {
  double p = 0.0;
  double dp = 0.0;
  double ddp = 0.0;
  for (auto it = coefficients_.rbegin(); it != coefficients_.rend(); ++it) {
    ddp = ddp * t_s + 2.0 * dp;
    dp = dp * t_s + p;
    p = p * t_s + *it;
  }
  return {p, dp, ddp};
}

}  // namespace edgestamp::sim
