// The axis and loops both PLL test files use: 1 us ticks (T = 1 ms is 1000 ticks), 0.01 rad
// per count, a bandwidth of 100 rad/s.
#pragma once

#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "pll_tracker.hpp"
#include "strategy_registry.hpp"

namespace edgestamp::test {

inline constexpr double kClockHz = 1e6;
inline constexpr double kRadPerCount = 0.01;
inline constexpr double kOmega100Hz = 50.0 / std::numbers::pi;  // omega = 2 pi f = 100 rad/s

inline Sample sample_at(std::int64_t ticks, std::int64_t count) {
  return {ticks, count, nullptr, 0, 0, 0, 0};
}

inline PllTrackerEstimator make(std::uint32_t order, double bandwidth_hz = kOmega100Hz,
                                double rad_per_count = kRadPerCount) {
  return PllTrackerEstimator(Axis{kClockHz, rad_per_count},
                             PllTrackerConfig{bandwidth_hz, order, 1000.0});
}

inline std::unique_ptr<Estimator> create(const std::vector<edgestamp_param>& params) {
  return create_strategy("pll", Axis{kClockHz, kRadPerCount}, params.data(), params.size());
}

}  // namespace edgestamp::test
