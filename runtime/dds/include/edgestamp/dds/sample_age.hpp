// How old a card's sample is when the host (or a subscriber) handles it, from what every batch
// already carries: the sample's instant since the card's sample 0 (sequence / rate) and the
// card's steady-clock publish stamp. The wire has no sample instant on a shared clock, but a
// card samples on a fixed grid, instant_k = E + k / rate, and publishes each sample after its
// instant, p_k >= instant_k. So the least p_j - j / rate seen is E (to within the card's
// fastest wake-up), and the age at `now` is now - E - k / rate: a card that stalled and
// published an old sample late shows it, however fresh its publish stamp.
//
// That needs the card's steady clock to be the reader's, as on one machine: then the least
// transit seen (now - p) is small and not negative. On two machines the clocks' offset is
// arbitrary, and the reader's own clock stands in: E is then the least now_j - j / rate seen,
// so the age is the delay beyond the timeliest sample's (the least transit counts as zero).
// The minima rise by kDriftPerSecond of the samples' time, so that two crystals drifting
// apart (or a card period rounded to whole ns) never make every sample late in a long run.
//
// No allocation, no lock: called on the host's real-time path.
#pragma once

#include <algorithm>

namespace edgestamp {

class SampleAge {
 public:
  // 100 ppm: more than any two crystals drift apart; a real 2 s stall gains 0.2 ms of forgiving.
  static constexpr double kDriftPerSecond = 1e-4;
  // A least transit in [0, 1 s) is taken for one clock shared by both ends.
  static constexpr double kSharedClockLimitNs = 1e9;

  // The age (ns) at `now_ns` of the sample at `instant_ns` since the card's sample 0, which the
  // card stamped `publish_ns` (its steady clock). Samples in increasing instant order; a new
  // run of the card needs restart() first.
  double observe(double instant_ns, long long publish_ns, long long now_ns) noexcept {
    // In double: a wire stamp may be anything, and a difference of two long longs overflow.
    const double publish = static_cast<double>(publish_ns);
    const double now = static_cast<double>(now_ns);
    const double card_offset = publish - instant_ns;  // >= E on the card's clock
    const double reader_offset = now - instant_ns;    // >= E on the reader's clock
    const double transit = now - publish;
    if (!started_) {
      started_ = true;
      card_epoch_ns_ = card_offset;
      reader_epoch_ns_ = reader_offset;
      least_transit_ns_ = transit;
    } else {
      const double forgiven = kDriftPerSecond * std::max(0.0, instant_ns - last_instant_ns_);
      card_epoch_ns_ = std::min(card_epoch_ns_ + forgiven, card_offset);
      reader_epoch_ns_ = std::min(reader_epoch_ns_ + forgiven, reader_offset);
      least_transit_ns_ = std::min(least_transit_ns_ + forgiven, transit);
    }
    last_instant_ns_ = instant_ns;
    const bool shared_clock = least_transit_ns_ >= 0.0 && least_transit_ns_ < kSharedClockLimitNs;
    return reader_offset - (shared_clock ? card_epoch_ns_ : reader_epoch_ns_);
  }

  // A new run of the card (its sample 0 again) or another card: learn E anew.
  void restart() noexcept { started_ = false; }

 private:
  bool started_ = false;
  double card_epoch_ns_ = 0.0;
  double reader_epoch_ns_ = 0.0;
  double least_transit_ns_ = 0.0;
  double last_instant_ns_ = 0.0;
};

}  // namespace edgestamp
