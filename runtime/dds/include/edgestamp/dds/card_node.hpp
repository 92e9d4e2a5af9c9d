// `edgestamp card`: one simulated (or replayed) counter card per axis, publishing one event
// batch per axis per controller period (or one frame of all axes: dds.samples: per_period),
// paced by the steady clock with absolute deadlines (no drift), plus the simulator's ground
// truth.
//
// A card never replays a backlog. One that wakes up more than `backlog` periods after a
// sample instant (stopped, starved of CPU) skips those periods as a counter card keeps
// counting while nobody reads it: their samples are computed (the simulation's time and
// position move on, cheaply: no DDS) but not published, its sequence numbers jump, so the host
// sees SEQUENCE_GAP, and `missed_periods` counts them. `backlog` is the larger of the events
// history depth (a keep-last reader never gets more of a burst anyway) and
// dds.stale_after_periods (what the host still counts as fresh); the late periods it does
// publish are flagged LATE by the host when older than stale_after_periods.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/frames.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct CardNodeStats {
  std::uint64_t periods = 0;  // controller periods run, published or skipped (missed_periods)
  std::uint64_t batches = 0;  // axis batches written (all axes, also inside frames)
  std::uint64_t frames = 0;   // per_period: frames written
  // Periods skipped, not published: the card woke more than `backlog` periods after them.
  std::uint64_t missed_periods = 0;
  std::uint64_t late_periods = 0;  // published more than one period after their instant
  std::uint64_t events = 0;
  std::uint64_t events_lost = 0;  // FIFO overflow, reported in the batches
  std::uint64_t write_failures = 0;
  // Reads where no card had a sample in time (a stalled driver); nothing was published.
  std::uint64_t stalls = 0;
  // dds.zero_copy: writes that found no free sample in the writer's pool and were copied.
  std::uint64_t loans_refused = 0;
};

// RawBatch -> wire type: at most MAX_BATCH_EVENTS events, the newest; the rest is counted
// into overflow_count, as a full FIFO would.
void to_message(std::uint32_t axis, const RawBatch& batch, const CardProperties& properties,
                msg::EncoderEventBatch& out);

class CardNode {
 public:
  // Builds every axis' card and the writers. Throws Error for a bad configuration.
  CardNode(const RuntimeConfig& config, DdsContext& dds);

  // Publishes until `stop`, `max_periods` periods (0: until the cards run out), or every
  // card is exhausted. `paced` false: as fast as possible (tests, benchmarks); with
  // card.paced_by: driver the drivers' blocking reads set the pace instead of the clock.
  CardNodeStats run(const std::atomic<bool>& stop, std::uint64_t max_periods, bool paced);

  // Waits up to `timeout_s` for `count` matched readers of the events topic.
  bool wait_for_readers(int count, double timeout_s) const;

  // One line per card whose driver keeps counters of its own (card_abi.h statistics()).
  std::vector<std::string> driver_statistics() const;

 private:
  enum class Period { kPublished, kStalled, kEnded };
  // One period of every axis: published (some card had a sample), stalled (none had, and a
  // card is stalled), or ended (every card is exhausted).
  Period publish_batches(CardNodeStats& stats);
  Period publish_frame(std::uint64_t sequence, CardNodeStats& stats);
  // Advances every card over `periods` periods without publishing; returns how many periods
  // the longest-lived card advanced (fewer when every card ran out, or a stop came).
  std::uint64_t skip_periods(std::uint64_t periods, const std::atomic<bool>& stop);

  struct Axis {
    std::uint32_t id;
    std::unique_ptr<CounterCard> card;
  };
  std::vector<Axis> axes_;
  double rate_hz_;
  std::uint64_t backlog_periods_;  // the most periods late a sample is still published
  bool per_period_;
  bool paced_by_driver_ = false;  // card.paced_by: driver: the cards' reads set the pace
  bool loans_;
  eprosima::fastdds::dds::DataWriter* events_writer_;
  eprosima::fastdds::dds::DataWriter* truth_writer_;
  // Reused from period to period: no allocation once their storage has grown.
  RawBatch batch_;
  msg::EncoderEventBatch message_;
  msg::GroundTruth truth_;
  msg::EncoderEventFrame frame_;
  msg::GroundTruthFrame truth_frame_;
};

}  // namespace edgestamp
