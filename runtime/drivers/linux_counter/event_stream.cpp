#include "event_stream.hpp"

#include <linux/counter.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

namespace edgestamp::linux_counter {

// The layout the kernel copies to user space (include/uapi/linux/counter.h); recorded
// streams are read with it too, in this machine's byte order.
static_assert(sizeof(struct counter_event) == kRecordSize);
static_assert(offsetof(struct counter_event, timestamp) == 0);
static_assert(offsetof(struct counter_event, value) == 8);
static_assert(offsetof(struct counter_event, watch) == 16);
static_assert(sizeof(struct counter_watch) == 6);
static_assert(offsetof(struct counter_event, status) == 22);

namespace {

constexpr std::size_t kWatchOffset = offsetof(struct counter_event, watch);
constexpr std::size_t kStatusOffset = offsetof(struct counter_event, status);
constexpr std::uint64_t kNanosPerSecond = 1000000000u;

std::uint64_t load64(const std::uint8_t* bytes) {
  std::uint64_t value = 0;
  std::memcpy(&value, bytes, sizeof value);
  return value;
}

// A record the kernel could have written for some other watch: valid component type and
// scope for each other, an event number, a status that is an errno. Anything else at a
// record boundary means the stream is out of step (bytes lost or inserted).
bool well_formed(const std::uint8_t* record) {
  const std::uint8_t type = record[kWatchOffset + 0];
  const std::uint8_t scope = record[kWatchOffset + 1];
  const std::uint8_t event = record[kWatchOffset + 4];
  const std::uint8_t status = record[kStatusOffset];
  if (type > COUNTER_COMPONENT_EXTENSION || scope > COUNTER_SCOPE_COUNT) return false;
  if (type == COUNTER_COMPONENT_SIGNAL && scope != COUNTER_SCOPE_SIGNAL) return false;
  if ((type == COUNTER_COMPONENT_COUNT || type == COUNTER_COMPONENT_FUNCTION ||
       type == COUNTER_COMPONENT_SYNAPSE_ACTION) &&
      scope != COUNTER_SCOPE_COUNT) {
    return false;
  }
  return event < 32 && status <= 133;  // 133: EHWPOISON, the largest Linux errno
}

}  // namespace

EventStream::EventStream(const Settings& settings)
    : mask_(settings.counter_mask()),
      stream_clock_(settings.sample_clock == SampleClock::kStream),
      infer_lost_(settings.infer_lost),
      rate_hz_(settings.rate_hz),
      integer_rate_(0),
      last_count_(settings.initial_count) {
  watch_[0] = COUNTER_COMPONENT_COUNT;
  watch_[1] = COUNTER_SCOPE_COUNT;
  watch_[2] = settings.count;  // parent: the Count
  watch_[3] = 0;               // id: unused for the count value itself
  watch_[4] = settings.event;
  watch_[5] = settings.channel;
  if (std::floor(rate_hz_) == rate_hz_) integer_rate_ = static_cast<std::uint64_t>(rate_hz_);
  const std::size_t records = std::clamp<std::size_t>(settings.fifo_depth, 64, 2048) + 1;
  buffer_.assign(records * kRecordSize, 0);
  ring_.assign(settings.fifo_depth, edgestamp_card_event{});
}

std::uint64_t EventStream::grid(std::uint64_t n) const {
  if (integer_rate_ > 0) {
    // Exact: floor(n * 1e9 / rate) without overflowing for 584 years of samples.
    return (n / integer_rate_) * kNanosPerSecond +
           ((n % integer_rate_) * kNanosPerSecond) / integer_rate_;
  }
  return static_cast<std::uint64_t>(
      std::floor(static_cast<long double>(n) * 1e9L / static_cast<long double>(rate_hz_)));
}

std::uint64_t EventStream::grid_index(std::uint64_t ticks) const {
  std::uint64_t n = 0;
  if (integer_rate_ > 0) {
    n = (ticks / kNanosPerSecond) * integer_rate_ +
        ((ticks % kNanosPerSecond) * integer_rate_) / kNanosPerSecond;
  } else {
    n = static_cast<std::uint64_t>(
        std::floor(static_cast<long double>(ticks) * static_cast<long double>(rate_hz_) / 1e9L));
  }
  // Whatever the rounding above, the first event lies in [grid(n), grid(n + 1)).
  while (n > 0 && grid(n) > ticks) --n;
  while (grid(n + 1) <= ticks) ++n;
  return n;
}

void EventStream::begin_sample(std::uint64_t now_ns) {
  if (stream_clock_) {
    instant_known_ = grid_set_;
    if (grid_set_) instant_ = grid(grid_origin_ + sample_index_);
    return;
  }
  // Two reads within one nanosecond would give the estimators a sample that does not
  // advance: keep the instants increasing.
  instant_ = (stats_.samples > 0 && now_ns <= instant_) ? instant_ + 1 : now_ns;
  instant_known_ = true;
}

std::uint8_t* EventStream::free_space(bool whole_records, std::size_t& size) {
  if (head_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + head_, tail_ - head_);
    tail_ -= head_;
    head_ = 0;
  }
  size = buffer_.size() - tail_;
  if (whole_records) size -= size % kRecordSize;
  return buffer_.data() + tail_;
}

void EventStream::commit(std::size_t bytes) {
  tail_ += std::min(bytes, buffer_.size() - tail_);
  stats_.bytes += bytes;
  // The read ended inside a record of the stream: the rest comes with a later read.
  if (stats_.bytes % kRecordSize != 0) ++stats_.short_reads;
}

void EventStream::parse() {
  if (has_held_ && instant_known_ && held_.ticks <= instant_) {
    has_held_ = false;
    accept(held_);
  }
  while (!has_held_ && tail_ - head_ >= kRecordSize) step();
}

void EventStream::step() {
  const std::uint8_t* record = buffer_.data() + head_;
  if (std::memcmp(record + kWatchOffset, watch_, sizeof watch_) != 0) {
    // Not ours: skip one byte and look for the next record of our watch. Whole well-formed
    // records skipped are another watch's; anything else is garbage (close_span).
    if (span_len_ % kRecordSize == 0 && !well_formed(record)) span_foreign_ok_ = false;
    ++span_len_;
    ++head_;
    return;
  }
  close_span();
  const std::uint64_t ticks = load64(record + offsetof(struct counter_event, timestamp));
  const std::uint64_t value = load64(record + offsetof(struct counter_event, value));
  const std::uint8_t status = record[kStatusOffset];
  head_ += kRecordSize;
  ++stats_.records;
  if (status != 0) {
    // The kernel could not read the count for this event (status is its errno).
    ++stats_.bad_status;
    ++pending_lost_;
    ++lost_since_event_;
    return;
  }
  if (any_event_ && ticks < last_ticks_) {
    ++stats_.backwards;
    ++pending_lost_;
    ++lost_since_event_;
    return;
  }
  const edgestamp_card_event event{ticks, value & mask_};
  if (infer_lost_ && any_event_) {
    // One count per event: a jump of d counts (either way, modulo the counter's width) means
    // d - 1 events the kernel dropped (its FIFO discards silently when full), less those
    // already counted as rejected records since the previous event.
    const std::uint64_t up = (event.count - last_value_) & mask_;
    const std::uint64_t distance = std::min(up, (mask_ - up + 1) & mask_);
    if (distance > 1 + lost_since_event_) {
      const std::uint64_t missing = distance - 1 - lost_since_event_;
      stats_.inferred_lost += missing;
      pending_lost_ += missing;
    }
  }
  any_event_ = true;
  last_ticks_ = ticks;
  last_value_ = event.count;
  lost_since_event_ = 0;
  if (stream_clock_ && !grid_set_) {
    grid_origin_ = grid_index(ticks);
    grid_set_ = true;
    instant_ = grid(grid_origin_);
    instant_known_ = true;
  }
  if (ticks > instant_) {
    held_ = event;
    has_held_ = true;
    return;
  }
  accept(event);
}

void EventStream::accept(const edgestamp_card_event& event) {
  if (ring_size_ == ring_.size()) {
    // A full FIFO keeps the newest: the oldest is lost, and counted.
    ring_start_ = (ring_start_ + 1) % ring_.size();
    --ring_size_;
    ++stats_.dropped;
    ++lost_;
  }
  ring_[(ring_start_ + ring_size_) % ring_.size()] = event;
  ++ring_size_;
  lost_ += pending_lost_;
  pending_lost_ = 0;
}

std::uint64_t EventStream::span_lost() const {
  // Whole foreign records are one lost record each; garbage could have hidden up to one
  // record per started 24 bytes.
  if (span_foreign_ok_ && span_len_ % kRecordSize == 0) return span_len_ / kRecordSize;
  return (span_len_ + kRecordSize - 1) / kRecordSize;
}

void EventStream::close_span() {
  if (span_len_ == 0) return;
  const std::uint64_t lost = span_lost();
  pending_lost_ += lost - std::min(lost, span_reported_);
  lost_since_event_ += lost;
  if (span_foreign_ok_ && span_len_ % kRecordSize == 0) {
    stats_.foreign_watch += span_len_ / kRecordSize;
    stats_.records += span_len_ / kRecordSize;
  } else {
    stats_.garbage_bytes += span_len_;
    ++stats_.garbage_spans;
  }
  span_len_ = 0;
  span_foreign_ok_ = true;
  span_reported_ = 0;
}

void EventStream::end_of_stream() {
  if (has_held_) return;  // the bytes after a held event are parsed once it is delivered
  if (tail_ > head_) {
    // A record cut short by the end of the stream.
    if ((span_len_ % kRecordSize) == 0) span_foreign_ok_ = false;
    span_len_ += tail_ - head_;
    head_ = tail_;
  }
  close_span();
}

void EventStream::deliver(edgestamp_card_sample& sample) {
  // Garbage still being skipped is reported as it is found, not only when it ends.
  const std::uint64_t span = span_lost();
  if (span_len_ > 0 && span > span_reported_) {
    pending_lost_ += span - span_reported_;
    lost_since_event_ += span - span_reported_;
    span_reported_ = span;
  }
  // Losses after the newest event wait for the held event they precede; with none held
  // (the stream stopped or ended after them) they are reported now, not never.
  if (!has_held_) {
    lost_ += pending_lost_;
    pending_lost_ = 0;
  }
  const std::size_t capacity = sample.events != nullptr ? sample.event_capacity : 0;
  const std::size_t count = std::min(ring_size_, capacity);
  const std::size_t dropped = ring_size_ - count;
  stats_.dropped += dropped;
  lost_ += dropped;
  for (std::size_t i = 0; i < count; ++i) {
    sample.events[i] = ring_[(ring_start_ + dropped + i) % ring_.size()];
  }
  ring_start_ = 0;
  ring_size_ = 0;
  if (count > 0) last_count_ = sample.events[count - 1].count;

  sample.sample_ticks = instant_;
  sample.sample_count = last_count_;
  sample.event_count = static_cast<std::uint32_t>(count);
  sample.overflow_count = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(lost_, std::numeric_limits<std::uint32_t>::max()));
  lost_ = 0;
  sample.flags = 0;
  sample.card_skip = 0;
  sample.has_truth = 0;
  sample.truth_position_rad = 0.0;
  sample.truth_velocity_rad_s = 0.0;
  sample.truth_acceleration_rad_s2 = 0.0;
  stats_.events += count;
  ++stats_.samples;
  if (stream_clock_) ++sample_index_;
}

bool EventStream::drained() const {
  return ring_size_ == 0 && !has_held_ && head_ == tail_ && span_len_ == 0 && lost_ == 0 &&
         pending_lost_ == 0;
}

}  // namespace edgestamp::linux_counter
