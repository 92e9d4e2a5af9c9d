#include "edgestamp/core/host_status.hpp"

#include "edgestamp/estimator.hpp"

namespace edgestamp::status {

std::string describe(std::uint32_t bits) {
  static constexpr struct {
    std::uint32_t bit;
    const char* name;
  } kNames[] = {{kValid, "VALID"},
                {kWarmingUp, "WARMING_UP"},
                {kStandstillBound, "STANDSTILL_BOUND"},
                {kClamped, "CLAMPED"},
                {kBadInput, "BAD_INPUT"},
                {kEventsLost, "EVENTS_LOST"},
                {kCalibrated, "CALIBRATED"},
                {kSequenceGap, "SEQUENCE_GAP"},
                {kAxisReset, "AXIS_RESET"},
                {kInvalidBatch, "INVALID_BATCH"},
                {kStale, "STALE"},
                {kStarting, "STARTING"},
                {kLate, "LATE"}};
  std::string text;
  for (const auto& entry : kNames) {
    if ((bits & entry.bit) != 0) text += (text.empty() ? "" : "|") + std::string(entry.name);
  }
  return text.empty() ? "-" : text;
}

}  // namespace edgestamp::status
