// Bytes of struct counter_event records in, one sample's events out: the part of the Linux
// counter driver that knows no file descriptor. Every buffer is sized in the constructor; no
// member below allocates, locks or throws.
#ifndef EDGESTAMP_DRIVERS_LINUX_COUNTER_EVENT_STREAM_HPP
#define EDGESTAMP_DRIVERS_LINUX_COUNTER_EVENT_STREAM_HPP

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgestamp/card_abi.h"
#include "settings.hpp"

namespace edgestamp::linux_counter {

inline constexpr std::size_t kRecordSize = 24;  // sizeof(struct counter_event), asserted

struct StreamStats {
  std::uint64_t bytes = 0;
  std::uint64_t records = 0;  // complete records of our watch or a well-formed foreign one
  std::uint64_t events = 0;   // delivered
  std::uint64_t foreign_watch = 0;
  std::uint64_t bad_status = 0;
  std::uint64_t backwards = 0;
  std::uint64_t garbage_bytes = 0;
  std::uint64_t garbage_spans = 0;
  std::uint64_t short_reads = 0;    // reads that ended inside a record
  std::uint64_t dropped = 0;        // events beyond fifo_depth (or the host's capacity)
  std::uint64_t inferred_lost = 0;  // infer_lost: events missing between two values
  std::uint64_t samples = 0;
};

class EventStream {
 public:
  explicit EventStream(const Settings& settings);

  // Starts a sample. Monotonic clock: the instant is now_ns (kept increasing). Stream clock:
  // the next instant of the stream's grid, once its first event has set the grid.
  void begin_sample(std::uint64_t now_ns);
  bool instant_known() const { return instant_known_; }

  // Room for the next read(2) (whole records only for a character device, whose read
  // refuses less than one record), and how many bytes it returned.
  std::uint8_t* free_space(bool whole_records, std::size_t& size);
  void commit(std::size_t bytes);

  // Parses every complete record buffered; stops at an event later than the instant, which
  // waits ("held") for a later sample.
  void parse();
  bool holding() const { return has_held_; }

  // The source ended: a partial record left over is garbage.
  void end_of_stream();

  // Fills the sample: events with time stamps up to the instant, oldest first, the newest
  // min(fifo_depth, event_capacity) of them; the rest and every rejected record since the
  // previous sample are its overflow_count.
  void deliver(edgestamp_card_sample& sample);

  // Nothing is left to deliver or to report.
  bool drained() const;

  const StreamStats& stats() const { return stats_; }

 private:
  void step();
  void accept(const edgestamp_card_event& event);
  void close_span();
  std::uint64_t span_lost() const;
  std::uint64_t grid(std::uint64_t n) const;
  std::uint64_t grid_index(std::uint64_t ticks) const;

  // Configuration.
  std::uint8_t watch_[6];  // the counter_watch bytes our records carry
  std::uint64_t mask_;
  bool stream_clock_;
  bool infer_lost_;
  double rate_hz_;
  std::uint64_t integer_rate_;  // rate_hz when it is a whole number, else 0

  // Unparsed bytes [head_, tail_) of buffer_.
  std::vector<std::uint8_t> buffer_;
  std::size_t head_ = 0;
  std::size_t tail_ = 0;

  // Events up to the instant, oldest first, at most fifo_depth.
  std::vector<edgestamp_card_event> ring_;
  std::size_t ring_start_ = 0;
  std::size_t ring_size_ = 0;

  bool has_held_ = false;
  edgestamp_card_event held_{};
  bool any_event_ = false;
  std::uint64_t last_ticks_ = 0;
  std::uint64_t last_value_ = 0;        // masked value of the newest accepted event
  std::uint64_t lost_since_event_ = 0;  // rejected or garbage since that event
  std::uint64_t last_count_;

  // Bytes skipped since the last record of ours: foreign records if whole and well formed.
  std::uint64_t span_len_ = 0;
  bool span_foreign_ok_ = true;
  std::uint64_t span_reported_ = 0;  // of span_lost(), already in lost_

  // Losses are reported with the first event after them: the sample whose events show the
  // gap. lost_ belongs to the events delivered next; pending_lost_ came after the newest
  // accepted event and moves to lost_ when the next one is accepted.
  std::uint64_t lost_ = 0;
  std::uint64_t pending_lost_ = 0;

  bool instant_known_ = false;
  std::uint64_t instant_ = 0;
  bool grid_set_ = false;
  std::uint64_t grid_origin_ = 0;  // n0: the first event's period
  std::uint64_t sample_index_ = 0;

  StreamStats stats_;
};

}  // namespace edgestamp::linux_counter

#endif
