#include "edgestamp/sim/motion_profile.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include "edgestamp/core/error.hpp"

namespace edgestamp::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void require_finite_at_least_zero(const char* key, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    std::ostringstream message;
    message << "chirp profile: " << key << " = " << std::setprecision(12) << value
            << " is out of range (must be finite and >= 0)";
    throw Error(message.str());
  }
}

}  // namespace

SineProfile::SineProfile(double amplitude_rad, double frequency_hz, double offset_rad)
    : amplitude_rad_(amplitude_rad), omega_rad_s_(kTwoPi * frequency_hz), offset_rad_(offset_rad) {}

MotionState SineProfile::at(double t_s) const {
  const double s = std::sin(omega_rad_s_ * t_s);
  const double c = std::cos(omega_rad_s_ * t_s);
  return {offset_rad_ + amplitude_rad_ * s, amplitude_rad_ * omega_rad_s_ * c,
          -amplitude_rad_ * omega_rad_s_ * omega_rad_s_ * s};
}

double SineProfile::shortest_period_s() const {
  return omega_rad_s_ != 0.0 ? kTwoPi / std::fabs(omega_rad_s_)
                             : MotionProfile::shortest_period_s();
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

ConstantVelocityProfile::ConstantVelocityProfile(double velocity_rad_s, double offset_rad)
    : velocity_rad_s_(velocity_rad_s), offset_rad_(offset_rad) {}

MotionState ConstantVelocityProfile::at(double t_s) const {
  return {offset_rad_ + velocity_rad_s_ * t_s, velocity_rad_s_, 0.0};
}

ConstantAccelerationProfile::ConstantAccelerationProfile(double acceleration_rad_s2,
                                                         double initial_velocity_rad_s,
                                                         double offset_rad)
    : acceleration_rad_s2_(acceleration_rad_s2),
      initial_velocity_rad_s_(initial_velocity_rad_s),
      offset_rad_(offset_rad) {}

MotionState ConstantAccelerationProfile::at(double t_s) const {
  const double velocity_rad_s = initial_velocity_rad_s_ + acceleration_rad_s2_ * t_s;
  return {offset_rad_ + (initial_velocity_rad_s_ + 0.5 * acceleration_rad_s2_ * t_s) * t_s,
          velocity_rad_s, acceleration_rad_s2_};
}

VibrationProfile::VibrationProfile(double amplitude_rad, double frequency_hz, double offset_rad)
    : sine_(amplitude_rad, frequency_hz, offset_rad) {}

MotionState VibrationProfile::at(double t_s) const { return sine_.at(t_s); }

ChirpProfile::ChirpProfile(double amplitude_rad, double f0_hz, double f1_hz, double sweep_s,
                           double offset_rad)
    : amplitude_rad_(amplitude_rad),
      f0_hz_(f0_hz),
      f1_hz_(f1_hz),
      sweep_s_(sweep_s),
      offset_rad_(offset_rad) {
  require_finite_at_least_zero("f0_hz", f0_hz);
  require_finite_at_least_zero("f1_hz", f1_hz);
  require_finite_at_least_zero("sweep_s", sweep_s);
  if (sweep_s == 0.0) throw Error("chirp profile: sweep_s = 0 is out of range (must be > 0)");
}

MotionState ChirpProfile::at(double t_s) const {
  // phi and its derivatives; held frequency outside the sweep keeps phi and phi' continuous.
  double phase_rad = 0.0;
  double rate_rad_s = 0.0;
  double rate_dot_rad_s2 = 0.0;
  if (t_s < 0.0) {
    phase_rad = kTwoPi * f0_hz_ * t_s;
    rate_rad_s = kTwoPi * f0_hz_;
  } else if (t_s <= sweep_s_) {
    const double sweep_rate_hz_s = (f1_hz_ - f0_hz_) / sweep_s_;
    phase_rad = kTwoPi * (f0_hz_ + 0.5 * sweep_rate_hz_s * t_s) * t_s;
    rate_rad_s = kTwoPi * (f0_hz_ + sweep_rate_hz_s * t_s);
    rate_dot_rad_s2 = kTwoPi * sweep_rate_hz_s;
  } else {
    phase_rad = kTwoPi * (0.5 * (f0_hz_ + f1_hz_) * sweep_s_ + f1_hz_ * (t_s - sweep_s_));
    rate_rad_s = kTwoPi * f1_hz_;
  }
  const double s = std::sin(phase_rad);
  const double c = std::cos(phase_rad);
  return {offset_rad_ + amplitude_rad_ * s, amplitude_rad_ * c * rate_rad_s,
          amplitude_rad_ * (c * rate_dot_rad_s2 - s * rate_rad_s * rate_rad_s)};
}

double ChirpProfile::shortest_period_s() const {
  const double f_max_hz = std::fmax(f0_hz_, f1_hz_);
  return f_max_hz > 0.0 ? 1.0 / f_max_hz : MotionProfile::shortest_period_s();
}

}  // namespace edgestamp::sim
