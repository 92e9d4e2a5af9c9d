#include "edgestamp/dds/card_node.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {

void to_message(std::uint32_t axis, const RawBatch& batch, const CardProperties& properties,
                msg::EncoderEventBatch& out) {
  const std::size_t capacity = out.events().size();
  const std::size_t kept = std::min(batch.events.size(), capacity);
  const std::size_t dropped = batch.events.size() - kept;
  fill_axis_fields(axis, batch, properties, static_cast<std::uint32_t>(dropped), out);
  out.sequence_number(batch.sequence);
  out.rate_hz(properties.rate_hz);
  out.event_count(static_cast<std::uint32_t>(kept));
  for (std::size_t i = 0; i < kept; ++i) {
    out.events()[i].ticks(batch.events[dropped + i].ticks);
    out.events()[i].count(batch.events[dropped + i].count);
  }
}

CardNode::CardNode(const RuntimeConfig& config, DdsContext& dds)
    : rate_hz_(config.rate_hz),
      backlog_periods_(static_cast<std::uint64_t>(std::max(
          {1.0, static_cast<double>(config.dds.events.depth), config.dds.stale_after_periods}))),
      per_period_(config.dds.per_period()),
      loans_(dds.loans()) {
  for (const AxisEntry& entry : config.axes) {
    const bool by_driver = card_type(entry.card) == "driver" &&
                           entry.card.choice("paced_by", "host", {"host", "driver"}) == "driver";
    if (&entry != &config.axes.front() && by_driver != paced_by_driver_) {
      entry.card.fail_at("paced_by", "every axis of a card node is paced the same way");
    }
    paced_by_driver_ = by_driver;
    axes_.push_back({entry.id, make_card(entry.card)});
    if (axes_.back().card->properties().rate_hz != rate_hz_) {
      entry.card.fail_at("rate_hz", "every axis of a card node runs at the same rate");
    }
  }
  if (per_period_ && axes_.size() > msg::MAX_FRAME_AXES) {
    throw Error(config.file + ": axes: a frame holds at most " +
                std::to_string(msg::MAX_FRAME_AXES) + " axes (dds.samples: per_period)");
  }
  events_writer_ = dds.create_writer(per_period_ ? TopicKind::kEventFrames : TopicKind::kEvents);
  truth_writer_ = dds.create_writer(per_period_ ? TopicKind::kTruthFrames : TopicKind::kTruth);
  const std::uint32_t card = axes_.empty() ? 0 : axes_.front().id;
  frame_.card(card);
  frame_.rate_hz(rate_hz_);
  truth_frame_.card(card);
}

std::vector<std::string> CardNode::driver_statistics() const {
  std::vector<std::string> lines;
  for (const Axis& axis : axes_) {
    if (std::string line = axis.card->statistics(); !line.empty()) {
      lines.push_back("axis " + std::to_string(axis.id) + ": " + line);
    }
  }
  return lines;
}

bool CardNode::wait_for_readers(int count, double timeout_s) const {
  return wait_for_matches(events_writer_, count, timeout_s);
}

CardNode::Period CardNode::publish_batches(CardNodeStats& stats) {
  bool any = false;
  bool stalled = false;
  for (Axis& axis : axes_) {
    if (!axis.card->next(batch_)) {
      stalled = stalled || axis.card->stalled();
      continue;
    }
    any = true;
    std::uint32_t events = 0;
    std::uint32_t lost = 0;
    const bool written = write_sample(
        events_writer_, loans_, message_,
        [&](msg::EncoderEventBatch& m) {
          to_message(axis.id, batch_, axis.card->properties(), m);
          m.publish_time_ns(steady_now_ns());
          events = m.event_count();
          lost = m.overflow_count();
        },
        &stats.loans_refused);
    ++(written ? stats.batches : stats.write_failures);
    stats.events += events;
    stats.events_lost += lost;
    if (batch_.truth) {
      write_sample(
          truth_writer_, loans_, truth_,
          [&](msg::GroundTruth& t) {
            t.axis(axis.id);
            t.sequence_number(batch_.sequence);
            t.sample_time_s(batch_.t_s);
            t.position(batch_.truth->position_rad);
            t.velocity(batch_.truth->velocity_rad_s);
            t.acceleration(batch_.truth->acceleration_rad_s2);
          },
          &stats.loans_refused);
    }
  }
  return any ? Period::kPublished : stalled ? Period::kStalled : Period::kEnded;
}

CardNode::Period CardNode::publish_frame(std::uint64_t sequence, CardNodeStats& stats) {
  frame_.axes().resize(axes_.size());  // the entries keep their events' storage
  truth_frame_.axes().resize(axes_.size());
  std::size_t n = 0, truths = 0;
  std::uint64_t events = 0, lost = 0;
  bool stalled = false;
  for (Axis& axis : axes_) {
    if (!axis.card->next(batch_)) {
      stalled = stalled || axis.card->stalled();
      continue;
    }
    msg::AxisEvents& entry = frame_.axes()[n++];
    to_axis_events(axis.id, batch_, axis.card->properties(), entry);
    events += entry.events().size();
    lost += entry.overflow_count();
    truth_frame_.sample_time_s(batch_.t_s);
    if (batch_.truth) {
      msg::AxisTruth& t = truth_frame_.axes()[truths++];
      t.axis(axis.id);
      t.position(batch_.truth->position_rad);
      t.velocity(batch_.truth->velocity_rad_s);
      t.acceleration(batch_.truth->acceleration_rad_s2);
    }
  }
  if (n == 0) return stalled ? Period::kStalled : Period::kEnded;
  frame_.axes().resize(n);
  frame_.sequence_number(sequence);
  frame_.publish_time_ns(steady_now_ns());
  if (events_writer_->write(&frame_)) {
    ++stats.frames;
    stats.batches += n;
  } else {
    ++stats.write_failures;
  }
  stats.events += events;
  stats.events_lost += lost;
  if (truths > 0) {
    truth_frame_.axes().resize(truths);
    truth_frame_.sequence_number(sequence);
    truth_writer_->write(&truth_frame_);
  }
  return Period::kPublished;
}

namespace {
constexpr std::uint64_t kMaxSkippedPerWake = 1000;
}  // namespace

std::uint64_t CardNode::skip_periods(std::uint64_t periods, const std::atomic<bool>& stop) {
  std::uint64_t advanced = 0;
  for (Axis& axis : axes_) {
    if (stop.load(std::memory_order_relaxed)) break;
    std::uint64_t i = 0;
    while (i < periods && axis.card->next(batch_)) ++i;
    advanced = std::max(advanced, i);
  }
  return advanced;
}

CardNodeStats CardNode::run(const std::atomic<bool>& stop, std::uint64_t max_periods, bool paced) {
  using clock = std::chrono::steady_clock;
  const auto period = std::max(
      clock::duration(1),
      std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_)));
  const auto backlog = period * static_cast<long>(backlog_periods_);
  CardNodeStats stats;
  const auto start = clock::now();
  for (std::uint64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
    if (max_periods != 0 && k >= max_periods) break;
    if (paced && !paced_by_driver_) {
      // Absolute deadlines: a late period does not push the following ones back.
      const auto deadline = start + period * static_cast<long>(k);
      std::this_thread::sleep_until(deadline);
      auto late = clock::now() - deadline;
      if (late > backlog) {
        // Woken too late for these periods to be of use (stopped, or starved of CPU): every
        // period more than `backlog` old is skipped, not replayed, as a card that nobody read
        // in time. The cards still advance over them, so positions and time stay right.
        auto skip =
            static_cast<std::uint64_t>((late - backlog + period - clock::duration(1)) / period);
        // Bounded per wake-up: a card whose simulation is slower than real time (too many
        // axes for one core) would otherwise simulate ever longer skips and never publish
        // or see a stop again. It publishes at least once per kMaxSkippedPerWake periods.
        skip = std::min(skip, kMaxSkippedPerWake);
        if (max_periods != 0) skip = std::min(skip, max_periods - k);
        const std::uint64_t advanced = skip_periods(skip, stop);
        if (stop.load(std::memory_order_relaxed)) break;
        stats.missed_periods += advanced;
        stats.periods += advanced;
        if (advanced < skip) break;  // every card ran out meanwhile
        k += skip;
        if (max_periods != 0 && k >= max_periods) break;
        late -= period * static_cast<long>(skip);
      }
      if (late > period) ++stats.late_periods;
    }
    const Period period_result = per_period_ ? publish_frame(k, stats) : publish_batches(stats);
    if (period_result == Period::kEnded) break;
    if (period_result == Period::kStalled) {
      // A driver that had no sample in time: nothing is published for it (the host flags
      // its axes STALE) and the node keeps trying, stoppable between reads.
      ++stats.stalls;
      if (paced_by_driver_) --k;  // the period is the card's: it has not come yet
      continue;
    }
    ++stats.periods;
  }
  // A reliable reader gets the last batches too, even when the node exits right away.
  events_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  truth_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  return stats;
}

}  // namespace edgestamp
