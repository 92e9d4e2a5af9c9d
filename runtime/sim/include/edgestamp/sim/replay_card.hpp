// card.type: replay. Plays a recorded event log back as a counter card, so estimators can be
// compared on real encoder data exactly as they would run on the card that recorded it.
//
// The event log is a CSV file with the header `ticks,count` and one row per encoder
// transition: `ticks` is the raw time-stamp register, `count` the raw counter register right
// after the transition, both unsigned decimal integers that wrap at their register widths.
// Controller sample k is at tick first_sample_ticks + k * clock_hz / rate_hz (unwrapped).
//
// Rows must be in time order. Ticks are unwrapped row by row with the unsigned modular
// difference from the previous row, which cannot tell a step backwards from a jump forward
// of almost a full wrap; a difference above half the register range is therefore refused as
// "ticks go backwards or jump by more than half the register range". So consecutive events
// must be less than half a wrap apart (16 bits at 20 MHz: 1.6 ms). The first row is placed
// within half a wrap of first_sample_ticks, on either side: a log may start a little before
// the controller's first sample, and those events are delivered with sample 0.
//
// The optional truth CSV has the header `t,position,velocity,acceleration`, one row per
// sample, t in seconds since the first sample (within half a sample period of k / rate_hz).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/core/counter_card.hpp"

namespace edgestamp {

// Rows of an event log or a truth file a replay reads. The card keeps every event it
// replays (24 bytes each) and a truth row per sample (24 bytes), so this bounds its memory
// at about 800 MB per file whatever the file holds: 2^25 events is an hour of a 100-line
// encoder turning at 20 rev/s. A longer log is refused with this number in the message.
inline constexpr std::uint64_t kMaxReplayRows = std::uint64_t{1} << 25;

struct ReplaySettings {
  std::string events_path;  // event CSV `ticks,count`
  std::string truth_path;   // optional truth CSV `t,position,velocity,acceleration`
  double clock_hz = 0;      // time-stamp clock
  unsigned counter_bits = 32, timestamp_bits = 32;
  double counts_per_rev = 0;
  double rate_hz = 0;                    // controller sample rate; clock_hz / rate_hz integer
  std::uint64_t first_sample_ticks = 0;  // raw time-stamp register at sample 0
  std::uint64_t initial_count = 0;       // raw counter at sample 0 before any of its events
  double initial_position_rad = 0;       // position of initial_count
  std::uint64_t samples = 0;   // samples to replay; 0 = through the sample of the last event
  std::size_t fifo_depth = 0;  // events a sample can hold, newest kept; 0 = unlimited
  std::uint64_t max_rows = kMaxReplayRows;  // per file; a longer one is refused
};

class ReplayCard final : public CounterCard {
 public:
  // Reads and validates both files completely, so a bad row fails at startup rather than
  // in the middle of a run. Throws Error naming the key, or the file and line; a file of
  // more than kMaxReplayRows rows is refused at the first row beyond.
  explicit ReplayCard(const ReplaySettings& settings);

  // initial_position_rad here is the position of sample 0's counter reading, which differs
  // from the configured one (position of initial_count) when sample 0 has events.
  const CardProperties& properties() const override { return properties_; }

  bool next(RawBatch& batch) override;
  std::optional<std::uint64_t> total_samples() const override { return samples_; }

  // The number of batches next() delivers in all.
  std::uint64_t sample_count() const { return samples_; }

 private:
  void read_events(const ReplaySettings& settings);
  void read_truth(const std::string& path, std::uint64_t max_rows);

  CardProperties properties_;
  std::uint64_t ticks_per_sample_ = 0;
  std::uint64_t first_sample_ticks_ = 0;
  std::size_t fifo_depth_ = 0;
  std::uint64_t samples_ = 0;
  std::vector<RawEvent> events_;             // of the replayed samples only, in log order
  std::vector<std::uint64_t> event_sample_;  // the sample each event is delivered with
  std::vector<TruthSample> truth_;           // one per replayed sample, or empty

  std::uint64_t next_sample_ = 0;
  std::size_t next_event_ = 0;
  std::uint64_t count_raw_ = 0;  // counter register as of the last delivered sample
};

}  // namespace edgestamp
