// The set K of time stamping's fit, selected as SkipEventWindow selects it (eq. (5) of Merry et
// al.: every (sigma+1)-th event counted since the start, and §4.2's most recent event), with
// two additions for a cheap refit (issue 18): element i of K without a division, and a journal
// of what each push changed in K (the event added, the one it removed), from which the normal
// equations follow K by adding and removing single events (sliding_fit.hpp) instead of being
// re-accumulated over all n. tests/plugin/test_sliding_fit.cpp checks that K is SkipEventWindow's
// on long streams. Fixed capacity: nothing is allocated.
#pragma once

#include <array>
#include <cstdint>

#include "edgestamp/estimator.hpp"
#include "edgestamp/internal/skip_event_window.hpp"

namespace edgestamp {

class FitWindow {
 public:
  // Changes since clear_journal() that are kept; more, and the journal is incomplete (the fit
  // is then re-accumulated, which costs no more than replaying them).
  static constexpr std::uint32_t kJournalChanges = 4;
  struct Change {
    EdgeEvent added;
    EdgeEvent removed;
    bool removes;  // K was full: `removed` left it
  };

  // n events in K (2..kMaxFitEvents), skip sigma >= 0; `journal`: keep the journal (only a
  // sliding fit reads it).
  void configure(std::uint32_t events, std::uint32_t skip, bool journal = true) noexcept {
    events_ = events;
    stride_ = std::uint64_t{skip} + 1;
    journal_enabled_ = journal;
    reset();
  }

  void reset() noexcept {
    stored_count_ = 0;
    newest_stored_ = 0;
    phase_ = 0;
    has_latest_ = false;
    latest_is_stored_ = false;
    journal_count_ = 0;
    journal_complete_ = false;  // K changed as a whole
  }

  // Every event, in time order. Selected when its number since the start is 1 + i(sigma+1).
  void push(const EdgeEvent& event) noexcept {
    const bool selected = phase_ == 0;
    phase_ = phase_ + 1 == stride_ ? 0 : phase_ + 1;
    // Each push adds the event to K and removes one element when K is full: the previous most
    // recent event when it was not stored (§4.2 case 1), else the oldest stored one once all
    // n registers are in K (case 2; it is evicted, or no longer among the n - 1 newest).
    if (journal_enabled_ && journal_count_ < kJournalChanges) {
      Change& change = journal_[journal_count_++];
      change = {event, {}, false};
      if (has_latest_ && !latest_is_stored_) {
        change.removed = latest_;
        change.removes = true;
      } else if (stored_count_ == events_) {
        change.removed = stored(events_ - 1);
        change.removes = true;
      }
    } else {
      journal_complete_ = false;
    }
    latest_ = event;
    has_latest_ = true;
    latest_is_stored_ = selected;
    if (selected) {
      newest_stored_ = newest_stored_ + 1 == events_ ? 0 : newest_stored_ + 1;
      stored_[newest_stored_] = event;
      if (stored_count_ < events_) ++stored_count_;
    }
  }

  // Events the card dropped still advance the count, so the selection keeps its phase. K
  // itself does not change; the journal is closed all the same (a loss is rare, and the fit
  // after it is re-accumulated, as the refit rules of sliding_fit.hpp want).
  void count_lost(std::uint64_t lost) noexcept {
    phase_ = (phase_ + lost % stride_) % stride_;
    journal_complete_ = false;
  }

  std::uint32_t size() const noexcept {
    if (!has_latest_) return 0;
    if (latest_is_stored_) return stored_count_;
    return 1 + (stored_count_ < events_ - 1 ? stored_count_ : events_ - 1);
  }

  // Element i of K, i = 0 the most recent, i < size().
  const EdgeEvent& operator[](std::uint32_t i) const noexcept {
    if (!latest_is_stored_) {
      if (i == 0) return latest_;
      --i;
    }
    return stored(i);
  }
  const EdgeEvent& latest() const noexcept { return latest_; }

  // What K went through since the last clear_journal(), oldest change first; complete()
  // is false when something else happened (more changes, a reset, a loss).
  bool journal_complete() const noexcept { return journal_complete_; }
  std::uint32_t journal_size() const noexcept { return journal_count_; }
  const Change& journal(std::uint32_t i) const noexcept { return journal_[i]; }
  void clear_journal() noexcept {
    journal_count_ = 0;
    journal_complete_ = true;
  }

 private:
  // Stored register j back from the newest, j < stored_count_.
  const EdgeEvent& stored(std::uint32_t j) const noexcept {
    return stored_[newest_stored_ >= j ? newest_stored_ - j : newest_stored_ + events_ - j];
  }

  std::array<EdgeEvent, kMaxFitEvents> stored_{};
  EdgeEvent latest_{};
  std::array<Change, kJournalChanges> journal_{};
  std::uint32_t events_ = 2;
  std::uint64_t stride_ = 1;
  std::uint32_t stored_count_ = 0;
  std::uint32_t newest_stored_ = 0;
  std::uint64_t phase_ = 0;  // events since the start, modulo sigma + 1
  std::uint32_t journal_count_ = 0;
  bool journal_complete_ = false;
  bool journal_enabled_ = true;
  bool has_latest_ = false;
  bool latest_is_stored_ = false;
};

}  // namespace edgestamp
