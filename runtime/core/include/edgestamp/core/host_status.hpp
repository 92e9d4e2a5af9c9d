// Status bits the estimator host adds to an estimate (the plugin's own use bits 0..15).
#pragma once

#include <cstdint>
#include <string>

namespace edgestamp::status {

inline constexpr std::uint32_t kSequenceGap = 1u << 16;   // batches were lost before this one
inline constexpr std::uint32_t kAxisReset = 1u << 17;     // continuity lost: estimators restarted
inline constexpr std::uint32_t kInvalidBatch = 1u << 18;  // the batch was refused; values held
inline constexpr std::uint32_t kStale = 1u << 19;         // the card missed its deadline
// A new or changed card's estimators are being built, off the real-time path; values held.
inline constexpr std::uint32_t kStarting = 1u << 20;
// The sample instant was older than dds.stale_after_periods when the host processed it (a
// card that stalled, a repair, a host that fell behind): values kept, not VALID, since a
// controller must not take it for the current state.
inline constexpr std::uint32_t kLate = 1u << 21;

// "VALID|WARMING_UP|..." for logs and `edgestamp echo`.
std::string describe(std::uint32_t status);

}  // namespace edgestamp::status
