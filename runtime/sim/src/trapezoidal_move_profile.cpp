#include <cmath>
#include <iomanip>
#include <sstream>

#include "edgestamp/core/error.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp::sim {
namespace {

void require(const char* key, double value, bool zero_allowed) {
  if (!std::isfinite(value) || value < 0.0 || (value == 0.0 && !zero_allowed)) {
    std::ostringstream message;
    message << "trapezoidal move profile: " << key << " = " << std::setprecision(12) << value
            << " is out of range (must be finite and " << (zero_allowed ? ">=" : ">") << " 0)";
    throw Error(message.str());
  }
}

// One forward move of length `distance`, `tau` into it. Both the travelled and the remaining
// distance are formed directly, so the move ends exactly at +distance and the return move
// exactly at the start.
struct MovePoint {
  double travelled_rad;
  double remaining_rad;
  double velocity_rad_s;
  double acceleration_rad_s2;
};

}  // namespace

TrapezoidalMoveProfile::TrapezoidalMoveProfile(double distance_rad, double v_max_rad_s,
                                               double a_max_rad_s2, double dwell_s,
                                               double offset_rad)
    : distance_rad_(distance_rad),
      a_max_rad_s2_(a_max_rad_s2),
      dwell_s_(dwell_s),
      offset_rad_(offset_rad),
      peak_velocity_rad_s_(v_max_rad_s),
      accel_s_(0.0),
      cruise_s_(0.0) {
  require("distance_rad", distance_rad, false);
  require("v_max_rad_s", v_max_rad_s, false);
  require("a_max_rad_s2", a_max_rad_s2, false);
  require("dwell_s", dwell_s, true);
  // Accelerating to v_max and back down takes v_max^2 / a_max; a shorter move never reaches it.
  if (distance_rad * a_max_rad_s2 >= v_max_rad_s * v_max_rad_s) {
    accel_s_ = v_max_rad_s / a_max_rad_s2;
    cruise_s_ = std::fmax(0.0, distance_rad / v_max_rad_s - accel_s_);
  } else {
    peak_velocity_rad_s_ = std::sqrt(distance_rad * a_max_rad_s2);
    accel_s_ = peak_velocity_rad_s_ / a_max_rad_s2;
  }
}

MotionState TrapezoidalMoveProfile::at(double t_s) const {
  const double cycle = cycle_s();
  double tau = std::fmod(t_s, cycle);
  if (tau < 0.0) tau += cycle;
  if (tau >= cycle) tau = 0.0;  // a tiny negative fmod rounds up to the full cycle

  const double move = move_s();
  const auto forward = [&](double s) -> MovePoint {
    if (s < accel_s_) {
      const double travelled = 0.5 * a_max_rad_s2_ * s * s;
      return {travelled, distance_rad_ - travelled, a_max_rad_s2_ * s, a_max_rad_s2_};
    }
    if (s < accel_s_ + cruise_s_) {
      const double travelled =
          0.5 * a_max_rad_s2_ * accel_s_ * accel_s_ + peak_velocity_rad_s_ * (s - accel_s_);
      return {travelled, distance_rad_ - travelled, peak_velocity_rad_s_, 0.0};
    }
    const double to_go_s = move - s;
    const double remaining = 0.5 * a_max_rad_s2_ * to_go_s * to_go_s;
    return {distance_rad_ - remaining, remaining, a_max_rad_s2_ * to_go_s, -a_max_rad_s2_};
  };

  if (tau < move) {
    const MovePoint p = forward(tau);
    return {offset_rad_ + p.travelled_rad, p.velocity_rad_s, p.acceleration_rad_s2};
  }
  tau -= move;
  if (tau < dwell_s_) return {offset_rad_ + distance_rad_, 0.0, 0.0};
  tau -= dwell_s_;
  if (tau < move) {
    const MovePoint p = forward(tau);
    return {offset_rad_ + p.remaining_rad, -p.velocity_rad_s, -p.acceleration_rad_s2};
  }
  return {offset_rad_, 0.0, 0.0};
}

}  // namespace edgestamp::sim
