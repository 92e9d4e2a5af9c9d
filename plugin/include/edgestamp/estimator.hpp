// The strategy interface: one estimator instance per axis, configured once at creation,
// updated once per controller sample. The C++ names are views of the C ABI structs in
// plugin_abi.h, so a sample crosses the plugin boundary without a copy.
#pragma once

#include <cstdint>
#include <string>

#include "edgestamp/plugin_abi.h"

namespace edgestamp {

using Event = edgestamp_event;
using Sample = edgestamp_sample;
using Estimate = edgestamp_estimate;
using Axis = edgestamp_axis;

// Status bits of Estimate::status.
namespace status {
inline constexpr std::uint32_t kValid = EDGESTAMP_STATUS_VALID;
inline constexpr std::uint32_t kWarmingUp = EDGESTAMP_STATUS_WARMING_UP;
inline constexpr std::uint32_t kStandstillBound = EDGESTAMP_STATUS_STANDSTILL_BOUND;
inline constexpr std::uint32_t kClamped = EDGESTAMP_STATUS_CLAMPED;
inline constexpr std::uint32_t kBadInput = EDGESTAMP_STATUS_BAD_INPUT;
inline constexpr std::uint32_t kEventsLost = EDGESTAMP_STATUS_EVENTS_LOST;
inline constexpr std::uint32_t kCalibrated = EDGESTAMP_STATUS_CALIBRATED;
}  // namespace status

// Largest number of events a time-stamping fit may use (the `events` parameter).
inline constexpr std::uint32_t kMaxFitEvents = 64;
// Highest polynomial order of a time-stamping fit (the `order` parameter).
inline constexpr std::uint32_t kMaxFitOrder = 4;

class Estimator {
 public:
  virtual ~Estimator() = default;

  // Forget all history; the next update warms up again.
  virtual void reset() noexcept = 0;

  // One controller sample. Real-time code: no allocation, no locks, bounded work.
  // Always returns finite numbers; anything wrong with the input is in Estimate::status.
  virtual Estimate update(const Sample& sample) noexcept = 0;

  // Learned state to keep across runs (an edge calibration table) as text; empty when
  // nothing was learned since creation or restore_state(). Not real-time.
  virtual std::string learned_state() const { return {}; }

  // Restores what learned_state() returned, before the first update. Returns an empty string,
  // or a one-line reason the state was refused (the instance is then unchanged). Not
  // real-time.
  virtual std::string restore_state(const std::string& state) {
    return state.empty() ? std::string{} : "this estimator keeps no learned state";
  }

 protected:
  Estimator() = default;
  Estimator(const Estimator&) = default;
  Estimator& operator=(const Estimator&) = default;
};

}  // namespace edgestamp
