// Per-period frames: an axis packed into a frame and unpacked is the batch the card would
// have sent per axis; estimates survive the round trip; what a frame cannot hold is refused.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "edgestamp/dds/frames.hpp"
#include "edgestamp/dds/wire_batch.hpp"
#include "pipeline_fixture.hpp"

namespace edgestamp {
namespace {

// The fixture's axis, 1 s long.
const std::string kConfig = test::pipeline_config(1.0);

TEST(Frames, AnAxisThroughAFrameIsTheBatchTheCardSendsPerAxis) {
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(kConfig, "t.yaml"));
  auto card = make_card(config.axes[0].card);
  RawBatch raw;
  msg::EncoderEventFrame frame;
  frame.rate_hz(card->properties().rate_hz);
  frame.axes().resize(1);
  std::size_t batches = 0, with_events = 0;
  while (card->next(raw)) {
    msg::EncoderEventBatch direct;
    to_message(7, raw, card->properties(), direct);
    direct.publish_time_ns(1234);
    to_axis_events(7, raw, card->properties(), frame.axes()[0]);
    frame.sequence_number(raw.sequence);
    frame.publish_time_ns(1234);
    ASSERT_TRUE(wire_batch(direct) == wire_batch(frame, frame.axes()[0]))
        << "sample " << raw.sequence;
    ++batches;
    if (direct.event_count() > 0) ++with_events;
  }
  EXPECT_EQ(batches, 1000u);
  EXPECT_GT(with_events, 300u);  // the comparison saw events, not only empty samples (399)
}

TEST(Frames, MoreEventsThanABatchHoldsKeepTheNewestAndCountTheRest) {
  RawBatch raw;
  for (std::uint64_t i = 0; i < 100; ++i) raw.events.push_back({10 * i, i});
  raw.overflow_count = 3;
  msg::AxisEvents axis;
  to_axis_events(0, raw, CardProperties{}, axis);
  ASSERT_EQ(axis.events().size(), 64u);
  EXPECT_EQ(axis.events().front().count(), 36u);  // the oldest 36 are dropped, as by a FIFO
  EXPECT_EQ(axis.overflow_count(), 3u + 36u);
}

TEST(Frames, AForeignFrameWithTooManyEventsIsRefusedAndFlagged) {
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(kConfig, "t.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  auto card = make_card(config.axes[0].card);
  RawBatch raw;
  ASSERT_TRUE(card->next(raw));
  msg::EncoderEventFrame frame;
  frame.rate_hz(1000.0);
  frame.axes().resize(1);
  to_axis_events(0, raw, card->properties(), frame.axes()[0]);
  frame.axes()[0].events().resize(65);  // another writer ignoring MAX_BATCH_EVENTS
  const WireBatch batch = wire_batch(frame, frame.axes()[0]);
  EXPECT_EQ(batch.event_count, 65u);  // kept, so that the host's checks see it

  AxisPipeline pipeline(0, config.estimators, *plugin);
  HostStats stats;
  std::vector<msg::Estimate> out;
  ASSERT_EQ(pipeline.process(batch, stats, out), 2u);
  EXPECT_EQ(stats.invalid_batches, 1u);
  for (const msg::Estimate& e : out) {
    EXPECT_NE(e.status() & status::kInvalidBatch, 0u);
    EXPECT_EQ(e.status() & status::kValid, 0u);
  }
}

TEST(Frames, EstimatesRoundTripAndAnUnknownEstimatorIndexGivesNoName) {
  msg::EstimateFrame frame;
  set_estimator_names({"naive", "a_name_of_exactly_thirty_one_ch"}, frame);
  frame.source_sequence_number(42);
  frame.sample_time_s(0.042);
  frame.source_publish_time_ns(99);
  frame.host_processing_ns(7);
  AxisResult e;
  e.axis = 3;
  e.position = 1.5;
  e.velocity = -2.5;
  e.acceleration = 4.0;
  e.status = status::kValid | status::kAxisReset;
  e.events_used = 5;
  e.skip = 3;
  e.events_rejected = 1;
  append_estimate(e, 1, frame);
  append_estimate(e, 9, frame);  // no such estimator

  msg::Estimate back;
  to_estimate(frame, 0, back);
  EXPECT_STREQ(back.estimator().data(), "a_name_of_exactly_thirty_one_ch");
  EXPECT_EQ(back.axis(), 3u);
  EXPECT_EQ(back.position(), 1.5);
  EXPECT_EQ(back.velocity(), -2.5);
  EXPECT_EQ(back.acceleration(), 4.0);
  EXPECT_EQ(back.status(), e.status);
  EXPECT_EQ(back.events_used(), 5u);
  EXPECT_EQ(back.skip(), 3u);
  EXPECT_EQ(back.events_rejected(), 1u);
  EXPECT_EQ(back.source_sequence_number(), 42u);
  EXPECT_EQ(back.sample_time_s(), 0.042);
  EXPECT_EQ(back.source_publish_time_ns(), 99);
  EXPECT_EQ(back.host_processing_ns(), 7);
  to_estimate(frame, 1, back);
  EXPECT_STREQ(back.estimator().data(), "");
}

}  // namespace
}  // namespace edgestamp
