// Issue 6, "Bad input", batches on the wire: what the host's per-axis pipeline does with
// lost, repeated, reordered, foreign, empty and oversized batches. Whatever arrives, every
// estimate it publishes is finite, and what is not trustworthy carries a status bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "finite_estimate.hpp"
#include "pipeline_fixture.hpp"

namespace edgestamp {
namespace {

constexpr std::uint32_t kHostBits = 0xFFFF0000u;

class BadInputBatches : public test::PipelineFixture {
 protected:
  // Feeds one batch; every estimate it yields must be finite, whatever the batch held.
  std::size_t feed(const msg::EncoderEventBatch& batch) {
    const std::size_t n = pipeline_->process(batch, stats_, out_);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_TRUE(test::all_finite(out_[i])) << "sequence " << batch.sequence_number();
    }
    return n;
  }
  void feed_range(std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) feed(batches_[k]);
  }

  // The time stamping estimate (index 1) clean and close to the truth of sample k.
  void expect_recovered(std::size_t k) {
    EXPECT_EQ(out_[1].status(), status::kValid) << status::describe(out_[1].status());
    EXPECT_NEAR(out_[1].velocity(), truth_[k].velocity_rad_s, 1.5) << "sample " << k;
    EXPECT_NEAR(out_[1].position(), truth_[k].position_rad, 0.02) << "sample " << k;
  }
};

TEST_F(BadInputBatches, ReorderedPairDropsTheLateOneAndResetsOnce) {
  feed_range(0, 700);
  ASSERT_EQ(feed(batches_[701]), 2u);  // 700 overtaken: looks lost
  EXPECT_TRUE(out_[1].status() & status::kSequenceGap);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_EQ(feed(batches_[700]), 0u);  // then arrives late: older than the newest, dropped
  EXPECT_EQ(stats_.out_of_order, 1u);
  EXPECT_EQ(stats_.missing_batches, 1u);
  EXPECT_EQ(stats_.axis_resets, 1u);
  feed_range(702, 900);
  expect_recovered(899);
}

TEST_F(BadInputBatches, EveryBatchTwiceGivesExactlyTheCleanEstimates) {
  AxisPipeline clean(0, config_.estimators, *plugin_);
  HostStats clean_stats;
  std::vector<msg::Estimate> expected;
  for (std::size_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(feed(batches_[k]), 2u);
    clean.process(batches_[k], clean_stats, expected);
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_EQ(out_[i].velocity(), expected[i].velocity()) << k;
      ASSERT_EQ(out_[i].status(), expected[i].status()) << k;
    }
    ASSERT_EQ(feed(batches_[k]), 0u) << k;  // a reliable writer's repair, a second writer
  }
  EXPECT_EQ(stats_.duplicates, 1000u);
  EXPECT_EQ(stats_.axis_resets + stats_.missing_batches + stats_.out_of_order, 0u);
}

TEST_F(BadInputBatches, AnAxisReappearingAfterTwoSecondsIsResetKeepingItsPosition) {
  feed_range(0, 500);
  ASSERT_EQ(feed(batches_[2500]), 2u);       // the card was silent for 2 s (a cable, a restart)
  EXPECT_EQ(stats_.missing_batches, 2000u);  // 500 .. 2499
  for (const msg::Estimate& e : out_) {
    EXPECT_TRUE(e.status() & status::kSequenceGap) << status::describe(e.status());
    EXPECT_TRUE(e.status() & status::kAxisReset) << status::describe(e.status());
  }
  // The counter moved far less than half its range: the position carries over exactly.
  EXPECT_NEAR(out_[1].position(), truth_[2500].position_rad, 0.02);
  EXPECT_NEAR(out_[1].sample_time_s(), 2.5, 1e-12);
  feed_range(2501, 2700);
  expect_recovered(2699);
}

TEST_F(BadInputBatches, AForeignWriterWithAnotherClockRestartsTheAxisBothWays) {
  feed_range(0, 600);
  msg::EncoderEventBatch foreign = batches_[600];
  foreign.clock_hz(2.0 * foreign.clock_hz());  // same registers, read on another clock
  ASSERT_EQ(feed(foreign), 2u);
  for (const msg::Estimate& e : out_) {
    EXPECT_TRUE(e.status() & status::kAxisReset) << status::describe(e.status());
    EXPECT_TRUE(e.status() & status::kWarmingUp) << status::describe(e.status());
  }
  ASSERT_EQ(feed(batches_[601]), 2u);  // the real card again: another restart, not a mix
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_EQ(stats_.axis_resets, 2u);
  feed_range(602, 800);
  expect_recovered(799);
}

TEST_F(BadInputBatches, AForeignWriterWithAnotherRateOrResolutionRestartsTheAxis) {
  feed_range(0, 600);
  msg::EncoderEventBatch rate = batches_[600];
  rate.rate_hz(2000.0);
  ASSERT_EQ(feed(rate), 2u);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  msg::EncoderEventBatch resolution = batches_[601];
  resolution.counts_per_rev(4000.0);
  ASSERT_EQ(feed(resolution), 2u);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_EQ(stats_.axis_resets, 2u);
}

TEST_F(BadInputBatches, ForeignWidthsRestartTheAxis) {
  feed_range(0, 600);
  msg::EncoderEventBatch other = batches_[600];
  other.timestamp_bits(16);
  other.sample_ticks(other.sample_ticks() & 0xFFFF);
  for (auto& e : other.events()) e.ticks(e.ticks() & 0xFFFF);
  ASSERT_EQ(feed(other), 2u);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_EQ(stats_.axis_resets, 1u);
}

// A card whose numbers are legal on the wire but absurd: nothing may turn into infinity
// (sample_time_s = sequence / rate, rad_per_count = 2 pi / counts_per_rev) and nothing may
// throw out of the pipeline (it runs on the DDS listener thread: an exception ends the host).
TEST_F(BadInputBatches, ATinyButPositiveRateNeverPublishesAnInfiniteSampleTime) {
  feed_range(0, 600);
  msg::EncoderEventBatch tiny_rate = batches_[600];
  tiny_rate.rate_hz(std::numeric_limits<double>::denorm_min());
  std::size_t n = 0;
  EXPECT_NO_THROW(n = pipeline_->process(tiny_rate, stats_, out_));
  EXPECT_EQ(n, 2u);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(test::all_finite(out_[i]));
    EXPECT_FALSE(out_[i].status() & status::kValid) << status::describe(out_[i].status());
  }
}

TEST_F(BadInputBatches, ATinyButPositiveResolutionIsRefusedNotThrownOutOfTheHost) {
  feed_range(0, 600);
  msg::EncoderEventBatch tiny_resolution = batches_[600];
  tiny_resolution.counts_per_rev(std::numeric_limits<double>::denorm_min());  // 2 pi / it = inf
  std::size_t n = 0;
  EXPECT_NO_THROW(n = pipeline_->process(tiny_resolution, stats_, out_));
  EXPECT_EQ(n, 2u);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(test::all_finite(out_[i]));
    EXPECT_FALSE(out_[i].status() & status::kValid) << status::describe(out_[i].status());
  }
}

TEST_F(BadInputBatches, AnEmptyBatchAtStandstillIsOrdinaryAndOneThatMovedIsBadInput) {
  // At a turning point of the sine the card sees no edge for some samples: an empty batch
  // is ordinary data there, and nothing is flagged but the standstill bound.
  std::size_t quiet = 1;
  while (batches_[quiet].event_count() > 0 || batches_[quiet + 1].event_count() > 0) ++quiet;
  feed_range(0, quiet + 2);
  EXPECT_EQ(out_[1].status() & ~(status::kStandstillBound | status::kClamped), status::kValid)
      << quiet << ": " << status::describe(out_[1].status());
  // Events missing although the counter moved: the card lost them without saying so.
  std::size_t k = 600;
  while (batches_[k].event_count() == 0) ++k;
  feed_range(quiet + 2, k);
  msg::EncoderEventBatch moved = batches_[k];
  moved.event_count(0);
  ASSERT_EQ(feed(moved), 2u);
  EXPECT_TRUE(out_[1].status() & status::kBadInput) << status::describe(out_[1].status());
  EXPECT_TRUE(out_[1].status() & status::kValid);
  EXPECT_EQ(out_[1].status() & kHostBits, 0u) << status::describe(out_[1].status());
  feed_range(k + 1, k + 200);
  expect_recovered(k + 199);
}

TEST_F(BadInputBatches, AnAllZeroBatchIsRefusedAsInvalidAndHeld) {
  feed_range(0, 600);
  const double held = out_[1].velocity();
  msg::EncoderEventBatch zero;  // what a writer sends that never filled its sample
  ASSERT_EQ(feed(zero), 2u);
  EXPECT_EQ(out_[1].status(), status::kBadInput | status::kInvalidBatch)
      << status::describe(out_[1].status());
  EXPECT_EQ(out_[1].velocity(), held);
  EXPECT_EQ(stats_.invalid_batches, 1u);
}

TEST_F(BadInputBatches, AnAllZeroBatchDoesNotRewindTheSequence) {
  feed_range(0, 600);
  feed(msg::EncoderEventBatch{});  // sequence 0, refused as invalid
  ASSERT_EQ(feed(batches_[601]), 2u);
  // Only 600 is missing; a refused batch's sequence number says nothing.
  EXPECT_LE(stats_.missing_batches, 1u);
  EXPECT_EQ(stats_.duplicates + stats_.out_of_order, 0u);
}

TEST_F(BadInputBatches, ACorruptSequenceNumberDoesNotSilenceTheAxis) {
  feed_range(0, 600);
  msg::EncoderEventBatch corrupt = batches_[600];
  corrupt.counter_bits(0);                                                 // refused as invalid...
  corrupt.sequence_number(std::numeric_limits<std::uint64_t>::max() - 1);  // ...and garbage
  ASSERT_EQ(feed(corrupt), 2u);
  EXPECT_TRUE(out_[1].status() & status::kInvalidBatch);
  // The card's next batches must still be estimated, not dropped as "older".
  ASSERT_EQ(feed(batches_[601]), 2u);
  feed_range(602, 800);
  EXPECT_EQ(stats_.out_of_order, 0u);
  expect_recovered(799);
}

TEST_F(BadInputBatches, TheFirstBatchOfAnAxisInvalidGivesNoValidEstimate) {
  msg::EncoderEventBatch bad = batches_[0];
  bad.timestamp_bits(8);
  ASSERT_EQ(feed(bad), 2u);
  for (const msg::Estimate& e : out_) {
    EXPECT_EQ(e.status(), status::kBadInput | status::kInvalidBatch);
  }
  feed_range(1, 300);  // the card's next batches start the axis
  EXPECT_EQ(stats_.invalid_batches, 1u);
  expect_recovered(299);
}

TEST_F(BadInputBatches, OversizedEventCountsAreRefusedNeverRead) {
  feed_range(0, 600);
  const std::uint32_t sizes[] = {65, 1000, std::numeric_limits<std::uint32_t>::max()};
  std::uint64_t sequence = 600;
  for (std::uint32_t size : sizes) {
    msg::EncoderEventBatch big = batches_[sequence];
    big.event_count(size);
    ASSERT_EQ(feed(big), 2u) << size;
    EXPECT_EQ(out_[1].status(), status::kBadInput | status::kInvalidBatch) << size;
    ++sequence;
  }
  EXPECT_EQ(stats_.invalid_batches, 3u);
  feed_range(sequence, 800);
  expect_recovered(799);
}

TEST_F(BadInputBatches, GarbageEventsInAValidBatchAreFlaggedNotPublishedAsMotion) {
  feed_range(0, 600);
  msg::EncoderEventBatch garbage = batches_[600];
  garbage.event_count(64);
  std::uint64_t x = 12345;
  for (auto& e : garbage.events()) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;  // any bits at all
    e.ticks(x >> 7);
    e.count(x >> 3);
  }
  ASSERT_EQ(feed(garbage), 2u);
  EXPECT_TRUE(out_[1].status() & status::kBadInput) << status::describe(out_[1].status());
  feed_range(601, 900);
  EXPECT_EQ(out_[1].status() & kHostBits, 0u) << status::describe(out_[1].status());
}

TEST_F(BadInputBatches, OverflowReportedOnTheWireIsFlaggedEventsLost) {
  feed_range(0, 600);
  msg::EncoderEventBatch lossy = batches_[600];
  lossy.overflow_count(std::numeric_limits<std::uint32_t>::max());
  ASSERT_EQ(feed(lossy), 2u);
  for (const msg::Estimate& e : out_) {
    EXPECT_TRUE(e.status() & status::kEventsLost) << status::describe(e.status());
  }
}

}  // namespace
}  // namespace edgestamp
