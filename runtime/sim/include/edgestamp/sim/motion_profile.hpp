// Analytic motion profiles: the ground truth a simulated encoder is driven by. Every profile
// gives position, velocity and acceleration in closed form, so the simulator can solve its
// crossing instants exactly and estimators can be scored against exact derivatives.
#pragma once

#include <limits>
#include <vector>

namespace edgestamp::sim {

struct MotionState {
  double position_rad;
  double velocity_rad_s;
  double acceleration_rad_s2;
};

class MotionProfile {
 public:
  virtual ~MotionProfile() = default;
  virtual MotionState at(double t_s) const = 0;

  // The shortest time scale on which the velocity can change sign twice (the period of the
  // fastest oscillation); the simulator's step is kept well below it. Infinite for profiles
  // whose velocity changes sign at most once overall.
  virtual double shortest_period_s() const { return std::numeric_limits<double>::infinity(); }

 protected:
  MotionProfile() = default;
  MotionProfile(const MotionProfile&) = default;
  MotionProfile& operator=(const MotionProfile&) = default;
};

// x(t) = offset + amplitude * sin(2 pi f t)
class SineProfile final : public MotionProfile {
 public:
  SineProfile(double amplitude_rad, double frequency_hz, double offset_rad);
  MotionState at(double t_s) const override;
  double shortest_period_s() const override;

 private:
  double amplitude_rad_;
  double omega_rad_s_;
  double offset_rad_;
};

// x(t) = sum_j c[j] t^j (exact test trajectories of any degree)
class PolynomialProfile final : public MotionProfile {
 public:
  explicit PolynomialProfile(std::vector<double> coefficients);
  MotionState at(double t_s) const override;

 private:
  std::vector<double> coefficients_;
};

// x(t) = offset + v t
class ConstantVelocityProfile final : public MotionProfile {
 public:
  ConstantVelocityProfile(double velocity_rad_s, double offset_rad);
  MotionState at(double t_s) const override;

 private:
  double velocity_rad_s_;
  double offset_rad_;
};

// x(t) = offset + v0 t + a t^2 / 2
class ConstantAccelerationProfile final : public MotionProfile {
 public:
  ConstantAccelerationProfile(double acceleration_rad_s2, double initial_velocity_rad_s,
                              double offset_rad);
  MotionState at(double t_s) const override;

 private:
  double acceleration_rad_s2_;
  double initial_velocity_rad_s_;
  double offset_rad_;
};

// Standstill at `offset` with a small sinusoidal vibration around it (the case where a
// direction reversal sits inside the estimator's window on every period).
class VibrationProfile final : public MotionProfile {
 public:
  VibrationProfile(double amplitude_rad, double frequency_hz, double offset_rad);
  MotionState at(double t_s) const override;
  double shortest_period_s() const override { return sine_.shortest_period_s(); }

 private:
  SineProfile sine_;
};

// Linear chirp x = offset + A sin(phi(t)), phi = 2 pi (f0 t + (f1 - f0) t^2 / (2 sweep)) on
// [0, sweep]. Outside the sweep the frequency is held with continuous phase and velocity:
// f0 before t = 0, f1 after t = sweep (the acceleration steps there, by A cos(phi) phi'').
// Throws edgestamp::Error unless f0_hz, f1_hz are finite and >= 0 and sweep_s finite and > 0.
class ChirpProfile final : public MotionProfile {
 public:
  ChirpProfile(double amplitude_rad, double f0_hz, double f1_hz, double sweep_s, double offset_rad);
  MotionState at(double t_s) const override;
  double shortest_period_s() const override;

 private:
  double amplitude_rad_;
  double f0_hz_;
  double f1_hz_;
  double sweep_s_;
  double offset_rad_;
};

// Point-to-point moves, repeated forever (also for t < 0, with period cycle_s()): from
// `offset` move +distance with a trapezoidal velocity profile (triangular when v_max is not
// reached), dwell, move -distance back to `offset`, dwell. Throws edgestamp::Error naming the
// key unless distance_rad, v_max_rad_s, a_max_rad_s2 are finite and > 0 and dwell_s finite
// and >= 0 (a zero dwell gives a continuous back-and-forth).
class TrapezoidalMoveProfile final : public MotionProfile {
 public:
  TrapezoidalMoveProfile(double distance_rad, double v_max_rad_s, double a_max_rad_s2,
                         double dwell_s, double offset_rad);
  MotionState at(double t_s) const override;
  double shortest_period_s() const override { return cycle_s(); }

  // The switching instants within one move, and the cycle: accelerate on [0, accel),
  // cruise on [accel, accel + cruise), decelerate until move_s; then dwell; the return move
  // starts at move_s + dwell_s.
  double accel_s() const { return accel_s_; }
  double cruise_s() const { return cruise_s_; }
  double move_s() const { return 2.0 * accel_s_ + cruise_s_; }
  double dwell_s() const { return dwell_s_; }
  double cycle_s() const { return 2.0 * (move_s() + dwell_s_); }
  double peak_velocity_rad_s() const { return peak_velocity_rad_s_; }

 private:
  double distance_rad_;
  double a_max_rad_s2_;
  double dwell_s_;
  double offset_rad_;
  double peak_velocity_rad_s_;
  double accel_s_;
  double cruise_s_;
};

}  // namespace edgestamp::sim
