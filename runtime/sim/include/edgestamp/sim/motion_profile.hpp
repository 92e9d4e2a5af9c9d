// Analytic motion profiles: the ground truth a simulated encoder is driven by.
#pragma once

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

 private:
  double amplitude_rad_;
  double omega_rad_s_;
  double offset_rad_;
};

// x(t) = sum_j c[j] t^j (constant velocity, constant acceleration, and exact test trajectories)
class PolynomialProfile final : public MotionProfile {
 public:
  explicit PolynomialProfile(std::vector<double> coefficients);
  MotionState at(double t_s) const override;

 private:
  std::vector<double> coefficients_;
};

}  // namespace edgestamp::sim
