// The raw accepted events of the last few hundred edges, in time order, for the two uses
// that need more than the n events of K: automatic skip, which reselects K from them with a
// σ that changes from sample to sample, and online edge calibration, which fits long runs of
// consecutive events. Capacity is fixed at creation (the only allocation); push() overwrites
// the oldest entry.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgestamp/internal/skip_event_window.hpp"
#include "estimate_guard.hpp"

namespace edgestamp {

class EventHistory {
 public:
  struct Entry {
    EdgeEvent event;
    bool lost;  // a placeholder for an event the card dropped: its time is a lower bound
  };

  // Allocates `capacity` entries (>= 1). Configuration time only.
  void configure(std::size_t capacity) {
    entries_.assign(capacity, Entry{});
    reset();
  }
  void reset() noexcept {
    size_ = 0;
    newest_ = 0;
  }

  void push(const EdgeEvent& event) noexcept { push_entry({event, false}); }

  // Events the card dropped still take their place in the sequence, so that a selection
  // every (σ+1)-th entry keeps its phase across the loss (as SkipEventWindow::count_lost
  // does). They happened after the newest kept event, whose time they get. More than the
  // capacity: nothing older is worth keeping.
  void push_lost(std::uint64_t lost) noexcept {
    if (size_ == 0) return;  // nothing to keep a phase against
    if (lost >= entries_.size()) {
      reset();
      return;
    }
    const EdgeEvent before = back(0).event;
    for (std::uint64_t i = 0; i < lost; ++i) push_entry({before, true});
  }

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return entries_.size(); }

  // Entry i back from the newest (i = 0 the newest), i < size().
  const Entry& back(std::size_t i) const noexcept {
    return entries_[newest_ >= i ? newest_ - i : newest_ + entries_.size() - i];
  }

  // How many of the held entries have ticks >= since_ticks: binary search, the times are
  // non-decreasing from oldest to newest.
  std::size_t count_since(std::int64_t since_ticks) const noexcept {
    std::size_t low = 0;  // back(i) is at or after since_ticks for every i < low
    std::size_t high = size_;
    while (low < high) {
      const std::size_t mid = low + (high - low) / 2;
      if (wrapping_sub(back(mid).event.ticks, since_ticks) >= 0) {
        low = mid + 1;
      } else {
        high = mid;
      }
    }
    return low;
  }

 private:
  void push_entry(const Entry& entry) noexcept {
    newest_ = newest_ + 1 == entries_.size() ? 0 : newest_ + 1;  // no division per event
    entries_[newest_] = entry;
    if (size_ < entries_.size()) ++size_;
  }

  std::vector<Entry> entries_;
  std::size_t size_ = 0;
  std::size_t newest_ = 0;
};

}  // namespace edgestamp
