// The events a time-stamping fit uses: eq. (5) of Merry et al. selects every (sigma+1)-th
// event counted since the estimator started, and §4.2 always adds the most recent event.
// Fixed capacity, no allocation: the window lives inside the estimator (and inside a
// simulated card that applies skip in hardware, as the paper's card does).
#pragma once

#include <array>
#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

// One event as the fit sees it: capture time and the edge that was crossed (in counts).
struct EdgeEvent {
  std::int64_t ticks;
  std::int64_t edge;
};

class SkipEventWindow {
 public:
  // n events in the fit (2..kMaxFitEvents), skip sigma >= 0.
  void configure(std::uint32_t events, std::uint32_t skip) {
    events_ = events;
    skip_ = skip;
    reset();
  }

  void reset() {
    stored_count_ = 0;
    newest_stored_ = 0;
    events_seen_ = 0;
    has_latest_ = false;
    latest_is_stored_ = false;
  }

  // Every event, in time order. Event number k = events_seen_ + 1 (1-based, as eq. (5)).
  void push(const EdgeEvent& event) {
    const bool selected = events_seen_ % (std::uint64_t{skip_} + 1) == 0;  // k = 1 + i(s+1)
    ++events_seen_;
    latest_ = event;
    has_latest_ = true;
    latest_is_stored_ = selected;
    if (selected) {
      newest_stored_ = (newest_stored_ + 1) % events_;
      stored_[newest_stored_] = event;
      if (stored_count_ < events_) ++stored_count_;
    }
  }

  // Events the card dropped still advance the count, so the selection keeps its phase
  // (with sigma = 3 every stored event stays the same edge of the same channel).
  void count_lost(std::uint64_t lost) { events_seen_ += lost; }

  // Size of the set K of §4.2.
  std::uint32_t size() const {
    if (!has_latest_) return 0;
    if (latest_is_stored_) return stored_count_;
    return 1 + (stored_count_ < events_ - 1 ? stored_count_ : events_ - 1);
  }

  // Element i of K, i = 0 the most recent. Case 1 of §4.2 (latest event not selected):
  // K = [k, k_s(N), ..., k_s(N-n+2)]; case 2: K = [k_s(N), ..., k_s(N-n+1)].
  const EdgeEvent& operator[](std::uint32_t i) const {
    if (!latest_is_stored_) {
      if (i == 0) return latest_;
      --i;
    }
    return stored_[(newest_stored_ + events_ - i) % events_];
  }

  const EdgeEvent& latest() const { return latest_; }
  bool empty() const { return !has_latest_; }
  std::uint64_t events_seen() const { return events_seen_; }
  std::uint32_t skip() const { return skip_; }

 private:
  std::array<EdgeEvent, kMaxFitEvents> stored_{};
  EdgeEvent latest_{};
  std::uint32_t events_ = 2;
  std::uint32_t skip_ = 0;
  std::uint32_t stored_count_ = 0;
  std::uint32_t newest_stored_ = 0;
  std::uint64_t events_seen_ = 0;
  bool has_latest_ = false;
  bool latest_is_stored_ = false;
};

}  // namespace edgestamp
