// The host's per-axis checks, without DDS: what reaches the estimators, what is flagged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "pipeline_fixture.hpp"

namespace edgestamp {
namespace {

const std::string kConfig = test::pipeline_config();

class AxisPipelineTest : public test::PipelineFixture {
 protected:
  std::size_t feed(const msg::EncoderEventBatch& batch) {
    return pipeline_->process(batch, stats_, out_);
  }

  // Every estimate finite; the time stamping estimate close to the truth once warmed up.
  void expect_sane(std::size_t k) {
    for (const msg::Estimate& e : out_) {
      EXPECT_TRUE(std::isfinite(e.position()) && std::isfinite(e.velocity()) &&
                  std::isfinite(e.acceleration()))
          << "sample " << k;
    }
    EXPECT_NEAR(out_[1].velocity(), truth_[k].velocity_rad_s, 1.5) << "sample " << k;
    EXPECT_NEAR(out_[1].position(), truth_[k].position_rad, 0.02) << "sample " << k;
  }
};

TEST_F(AxisPipelineTest, CleanStreamGivesWhatCompareComputes) {
  const CompareConfig compare = load_compare_config(ConfigNode::from_string(kConfig, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin_);
  ASSERT_EQ(reference.estimators[1].estimates.size(), batches_.size());
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    ASSERT_EQ(feed(batches_[k]), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const Estimate& expected = reference.estimators[i].estimates[k];
      ASSERT_EQ(out_[i].position(), expected.position) << k;
      ASSERT_EQ(out_[i].velocity(), expected.velocity) << k;
      ASSERT_EQ(out_[i].acceleration(), expected.acceleration) << k;
      ASSERT_EQ(out_[i].status(), expected.status) << k;
      ASSERT_EQ(out_[i].source_sequence_number(), k);
    }
  }
  EXPECT_EQ(stats_.batches, batches_.size());
  EXPECT_EQ(stats_.axis_resets + stats_.invalid_batches + stats_.missing_batches, 0u);
}

TEST_F(AxisPipelineTest, DuplicatesAndReorderedBatchesAreDroppedAndCounted) {
  for (std::size_t k = 0; k < 500; ++k) feed(batches_[k]);
  EXPECT_EQ(feed(batches_[499]), 0u);
  EXPECT_EQ(stats_.duplicates, 1u);
  EXPECT_EQ(feed(batches_[200]), 0u);
  EXPECT_EQ(stats_.out_of_order, 1u);
  ASSERT_EQ(feed(batches_[500]), 2u);
  EXPECT_EQ(out_[1].status() & 0xFFFF0000u, 0u) << status::describe(out_[1].status());
  expect_sane(500);
}

TEST_F(AxisPipelineTest, ASequenceGapResetsTheAxisAndKeepsThePosition) {
  for (std::size_t k = 0; k < 1000; ++k) feed(batches_[k]);
  ASSERT_EQ(feed(batches_[1005]), 2u);  // 1000..1004 lost
  EXPECT_EQ(stats_.missing_batches, 5u);
  EXPECT_TRUE(out_[1].status() & status::kSequenceGap);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_NEAR(out_[1].position(), truth_[1005].position_rad, 0.02);  // no jump in position
  for (std::size_t k = 1006; k < 1200; ++k) feed(batches_[k]);
  EXPECT_EQ(out_[1].status(), status::kValid) << status::describe(out_[1].status());
  expect_sane(1199);
}

TEST_F(AxisPipelineTest, TicksGoingBackwardsResetInsteadOfDecodingAJump) {
  for (std::size_t k = 0; k < 800; ++k) feed(batches_[k]);
  msg::EncoderEventBatch bad = batches_[800];
  bad.sample_ticks(batches_[799].sample_ticks() - 1000);
  bad.event_count(0);
  ASSERT_EQ(feed(bad), 2u);
  EXPECT_TRUE(out_[1].status() & status::kBadInput);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  for (std::size_t k = 801; k < 1000; ++k) feed(batches_[k]);
  expect_sane(999);
}

TEST_F(AxisPipelineTest, InvalidBatchesAreFlaggedAndHeldNeverDecoded) {
  for (std::size_t k = 0; k < 600; ++k) feed(batches_[k]);
  const double held_velocity = out_[1].velocity();
  std::vector<msg::EncoderEventBatch> bad(5, batches_[600]);
  bad[0].counter_bits(24);
  bad[1].timestamp_bits(0);
  bad[2].clock_hz(std::numeric_limits<double>::quiet_NaN());
  bad[3].event_count(65);
  bad[4].rate_hz(-1.0);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    bad[i].sequence_number(600 + i);
    ASSERT_EQ(feed(bad[i]), 2u) << i;
    EXPECT_EQ(out_[1].status(), status::kBadInput | status::kInvalidBatch) << i;
    EXPECT_EQ(out_[1].velocity(), held_velocity) << i;
    EXPECT_TRUE(std::isfinite(out_[1].sample_time_s())) << i;
  }
  EXPECT_EQ(stats_.invalid_batches, 5u);
  for (std::size_t k = 605; k < 800; ++k) feed(batches_[k]);
  expect_sane(799);
}

TEST_F(AxisPipelineTest, ARestartedCardCountingFromZeroIsANewRunNotAStaleBatch) {
  for (std::size_t k = 0; k < 600; ++k) feed(batches_[k]);
  for (std::size_t k = 0; k < 300; ++k) {
    ASSERT_EQ(feed(batches_[k]), 2u) << k;  // the card's second run
  }
  EXPECT_EQ(stats_.axis_resets, 1u);
  EXPECT_EQ(stats_.duplicates + stats_.out_of_order, 0u);
  expect_sane(299);
}

TEST_F(AxisPipelineTest, ABatchFromAnotherCardRestartsTheEstimators) {
  for (std::size_t k = 0; k < 600; ++k) feed(batches_[k]);
  msg::EncoderEventBatch other = batches_[600];
  other.counter_bits(16);
  other.sample_count(other.sample_count() & 0xFFFF);
  for (auto& e : other.events()) e.count(e.count() & 0xFFFF);
  ASSERT_EQ(feed(other), 2u);
  EXPECT_TRUE(out_[1].status() & status::kAxisReset);
  EXPECT_TRUE(out_[1].status() & status::kWarmingUp);
  EXPECT_EQ(stats_.axis_resets, 1u);
}

// A card's batches stamped as a card publishing at 1 kHz would: sample k at epoch + k ms,
// published `card_late_ns` after it, taken by the host `transit_ns` after that.
struct Timed {
  long long publish_ns;
  long long now_ns;
};
Timed timed(std::size_t k, long long epoch_ns, long long card_late_ns = 30'000,
            long long transit_ns = 70'000) {
  const long long publish = epoch_ns + static_cast<long long>(k) * 1'000'000 + card_late_ns;
  return {publish, publish + transit_ns};
}

class AxisPipelineLateTest : public AxisPipelineTest {
 protected:
  // Feeds batch k stamped by `t`, and the same batch to a pipeline that does not judge age.
  std::size_t feed_at(std::size_t k, Timed t) {
    msg::EncoderEventBatch b = batches_[k];
    b.publish_time_ns(t.publish_ns);
    untimed_->process(b, untimed_stats_, expected_);
    return pipeline_->process(b, stats_, out_, t.now_ns);
  }
  // Late, not VALID, and otherwise exactly what the untimed pipeline gave.
  void expect_late_with_values_kept(std::size_t k) {
    for (std::size_t i = 0; i < out_.size(); ++i) {
      EXPECT_NE(out_[i].status() & status::kLate, 0u)
          << k << ": " << status::describe(out_[i].status());
      EXPECT_EQ(out_[i].status() & status::kValid, 0u) << k;
      EXPECT_EQ(out_[i].status(), (expected_[i].status() | status::kLate) & ~status::kValid) << k;
      EXPECT_EQ(out_[i].velocity(), expected_[i].velocity()) << k;
      EXPECT_EQ(out_[i].position(), expected_[i].position()) << k;
    }
  }
  void expect_not_late(std::size_t k) {
    for (std::size_t i = 0; i < out_.size(); ++i) {
      EXPECT_EQ(out_[i].status(), expected_[i].status())
          << k << ": " << status::describe(out_[i].status());
    }
  }
  void SetUp() override {
    AxisPipelineTest::SetUp();
    pipeline_->flag_late_after(2);  // dds.stale_after_periods: 2 ms at 1 kHz
    untimed_ = std::make_unique<AxisPipeline>(0, config_.estimators, *plugin_);
  }
  std::unique_ptr<AxisPipeline> untimed_;
  HostStats untimed_stats_;
  std::vector<msg::Estimate> expected_;
};

TEST_F(AxisPipelineLateTest, ASampleOlderThanTheStaleThresholdIsLateNotValidWithItsValuesKept) {
  const long long epoch = 5'000'000'000'000;  // the card's steady clock at its sample 0
  for (std::size_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(feed_at(k, timed(k, epoch)), 2u);
    expect_not_late(k);
  }
  EXPECT_EQ(stats_.late, 0u);
  // The card stalled 5 ms between latching sample 1000 and publishing it: its publish stamp
  // is fresh, and the sample old all the same.
  feed_at(1000, timed(1000, epoch, 5'000'000));
  expect_late_with_values_kept(1000);
  // The host took sample 1001 3 ms after a timely publication (a repair, a host behind).
  feed_at(1001, timed(1001, epoch, 30'000, 3'000'000));
  expect_late_with_values_kept(1001);
  // 1.9 ms old in all: still fresh.
  feed_at(1002, timed(1002, epoch, 900'000, 1'000'000));
  expect_not_late(1002);
  for (std::size_t k = 1003; k < 1100; ++k) feed_at(k, timed(k, epoch));
  expect_not_late(1099);
  EXPECT_EQ(out_[1].status(), status::kValid) << status::describe(out_[1].status());
  EXPECT_EQ(stats_.late, 2u);
}

TEST_F(AxisPipelineLateTest, WithoutASharedClockTheExcessOverTheLeastDelayIsTheAge) {
  // The card's steady clock is 40 s behind the host's (another machine): every transit looks
  // 40 s long, and only what exceeds the least one counts.
  const long long epoch = 1'000'000'000'000;
  const long long offset = 40'000'000'000;
  for (std::size_t k = 0; k < 800; ++k) {
    feed_at(k, timed(k, epoch, 30'000, offset + 60'000 + static_cast<long long>(k % 7) * 100'000));
    expect_not_late(k);
  }
  feed_at(800, timed(800, epoch, 30'000, offset + 4'000'000));
  expect_late_with_values_kept(800);
  feed_at(801, timed(801, epoch, 30'000, offset + 60'000));
  expect_not_late(801);
  // And ahead of it (transit negative): the same.
  AxisPipeline ahead(0, config_.estimators, *plugin_);
  ahead.flag_late_after(2);
  HostStats stats;
  for (std::size_t k = 0; k < 300; ++k) {
    const Timed t = timed(k, epoch, 30'000, 60'000 - offset);
    msg::EncoderEventBatch b = batches_[k];
    b.publish_time_ns(t.publish_ns);
    ahead.process(b, stats, out_, t.now_ns);
  }
  EXPECT_EQ(stats.late, 0u);
}

TEST_F(AxisPipelineLateTest, ARestartedCardsNewSampleClockIsLearnedAnew) {
  const long long epoch = 2'000'000'000'000;
  for (std::size_t k = 0; k < 600; ++k) feed_at(k, timed(k, epoch));
  // Started again 10 s later: sample 0 of the new run is not 10 s late.
  for (std::size_t k = 0; k < 300; ++k) {
    feed_at(k, timed(k, epoch + 10'000'000'000));
    expect_not_late(k);
  }
  EXPECT_EQ(stats_.late, 0u);
}

TEST_F(AxisPipelineLateTest, WithoutATimeOrAThresholdNothingIsLate) {
  pipeline_->flag_late_after(0);  // dds.stale_after_periods: 0, never
  for (std::size_t k = 0; k < 300; ++k) {
    feed_at(k, timed(k, 0, k == 150 ? 1'000'000'000 : 30'000));  // sample 150 1 s late
  }
  EXPECT_EQ(stats_.late, 0u);
  AxisPipeline untimed(0, config_.estimators, *plugin_);
  untimed.flag_late_after(2);
  for (std::size_t k = 0; k < 300; ++k) {
    msg::EncoderEventBatch b = batches_[k];
    b.publish_time_ns(k == 150 ? 1'000'000'000 : 0);
    untimed.process(b, stats_, out_);  // no time given: not judged
  }
  EXPECT_EQ(stats_.late, 0u);
}

}  // namespace
}  // namespace edgestamp
