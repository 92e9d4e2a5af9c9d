// The tracking loop on the counter that ODrive and moteus use: a phase-locked loop whose
// position follows the count and whose integrator is the velocity (a third-order variant
// adds acceleration). Equations, gains and stability bounds: docs/estimators.md.
#pragma once

#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

struct PllTrackerConfig {
  double bandwidth_hz = 20.0;  // loop poles at -2*pi*bandwidth_hz (critically damped)
  std::uint32_t order = 2;     // 2: position, velocity; 3: also acceleration
  double rate_hz = 1000.0;     // controller rate, for the stability check at creation
};

// omega*T at and above which one update step is unstable (|pole| >= 1; the Jury test of the
// discrete characteristic polynomial): 2(sqrt 2 - 1) for order 2, sqrt(7/3) - 1 for order 3.
inline constexpr double kPllStableOmegaT2 = 0.8284271247461903;
inline constexpr double kPllStableOmegaT3 = 0.5275252316519468;

class PllTrackerEstimator final : public Estimator {
 public:
  // The config must already be validated (see strategy_registry.cpp).
  PllTrackerEstimator(const Axis& axis, const PllTrackerConfig& config);

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;

 private:
  void start_at_rest() noexcept;

  Axis axis_;
  double k1_per_s_;      // position gain: p += k1*T*e
  double k2_per_s2_;     // velocity gain: v += k2*T*e
  double k3_per_s3_;     // acceleration gain: a += k3*T*e (0 for order 2)
  double max_period_s_;  // a measured T at or above this makes the step unstable

  bool started_ = false;
  std::int64_t previous_ticks_ = 0;
  std::int64_t previous_count_ = 0;
  // Loop state in counts. The position is kept relative to the last count so that it stays
  // small and exact whatever the counter reads, and a wrap of the count is a small step.
  double offset_counts_ = 0.0;  // loop position - previous_count_
  double velocity_counts_s_ = 0.0;
  double acceleration_counts_s2_ = 0.0;
  Estimate last_estimate_{};
};

}  // namespace edgestamp
