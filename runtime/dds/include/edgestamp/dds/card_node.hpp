// `edgestamp card`: one simulated (or replayed) counter card per axis, publishing one event
// batch per axis per controller period (or one frame of all axes: dds.samples: per_period),
// paced by the steady clock with absolute deadlines (no drift), plus the simulator's ground
// truth.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/frames.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct CardNodeStats {
  std::uint64_t periods = 0;         // controller periods run
  std::uint64_t batches = 0;         // axis batches written (all axes, also inside frames)
  std::uint64_t frames = 0;          // per_period: frames written
  std::uint64_t missed_periods = 0;  // periods that started more than one period late
  std::uint64_t events = 0;
  std::uint64_t events_lost = 0;  // FIFO overflow, reported in the batches
  std::uint64_t write_failures = 0;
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
  // card is exhausted. `paced` false: as fast as possible (tests, benchmarks).
  CardNodeStats run(const std::atomic<bool>& stop, std::uint64_t max_periods, bool paced);

  // Waits up to `timeout_s` for `count` matched readers of the events topic.
  bool wait_for_readers(int count, double timeout_s) const;

 private:
  // One period of every axis; false when every card is exhausted.
  bool publish_batches(CardNodeStats& stats);
  bool publish_frame(std::uint64_t sequence, CardNodeStats& stats);

  struct Axis {
    std::uint32_t id;
    std::unique_ptr<CounterCard> card;
  };
  std::vector<Axis> axes_;
  double rate_hz_;
  bool per_period_;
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
