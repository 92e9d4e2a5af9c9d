// The DDS nodes end to end in one process. Hermetic: a domain id no other test holds,
// shared memory or loopback only, no multicast.
#include <gtest/gtest.h>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "in_process_nodes.hpp"

namespace edgestamp {
namespace {

// The nodes' configuration: 2 s of one axis with naive, ts0 and ts3, histories deep enough
// for a loaded machine.
test::DdsTestConfig config_of(const std::string& transport) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.transport = transport;
  c.duration_s = 2.0;
  c.depth = 2500;
  return c;
}

// Runs the card to its end, paced at 1 kHz as in a plant, then waits (20 s at most) until
// the subscriber has all three estimates of every batch.
CardNodeStats run_card(test::InProcessNodes& nodes) { return test::run_card_and_wait(nodes, 3); }

class InProcess : public ::testing::TestWithParam<std::string> {};

TEST_P(InProcess, EveryBatchYieldsOneEstimatePerEstimatorInOrderAsCompareComputes) {
  const std::string yaml = test::dds_test_yaml(config_of(GetParam()));
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::string, std::vector<msg::Estimate>> received;
  test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    // A deadline missed on a loaded machine republishes the last estimates flagged STALE:
    // not new samples (tests/dds/test_stale.cpp checks them).
    if ((e.status() & status::kStale) == 0) received[e.estimator().data()].push_back(e);
  });
  ASSERT_TRUE(nodes.matched());

  const CardNodeStats stats = run_card(nodes);
  ASSERT_EQ(stats.batches, 2000u);

  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  // Before our lock: with intraprocess delivery the host calls our callback (which
  // takes `mutex`) while it holds its own lock.
  const HostStats host_stats = nodes.host.stats();
  std::lock_guard<std::mutex> lock(mutex);
  test::expect_same_as_compare(received, reference);
  EXPECT_EQ(host_stats.estimates, 6000u);
  EXPECT_EQ(host_stats.missing_batches + host_stats.duplicates + host_stats.invalid_batches, 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, InProcess, ::testing::Values("shm", "udp", "intraprocess"));

// dds.samples: per_period. Three axes on identical cards (same seed) in one frame per period:
// each axis must still get exactly what compare computes, in order, none lost or repeated.
class PerPeriod : public ::testing::TestWithParam<std::string> {};

TEST_P(PerPeriod, EveryFrameYieldsOneEstimateFrameWithEveryAxisAsCompareComputes) {
  test::DdsTestConfig c = config_of(GetParam());
  c.samples = "per_period";
  c.axes = "[{id: 0}, {id: 5}, {id: 9}]";
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  ASSERT_TRUE(config.dds.per_period());
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::pair<std::uint32_t, std::string>, std::vector<msg::Estimate>> received;
  test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if ((e.status() & status::kStale) == 0) received[{e.axis(), e.estimator().data()}].push_back(e);
  });
  ASSERT_TRUE(nodes.matched());

  const CardNodeStats stats = run_card(nodes);
  ASSERT_EQ(stats.frames, 2000u);
  ASSERT_EQ(stats.batches, 3u * 2000u);

  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  // Before our lock: with intraprocess delivery the host calls our callback (which
  // takes `mutex`) while it holds its own lock.
  const HostStats host_stats = nodes.host.stats();
  std::lock_guard<std::mutex> lock(mutex);
  for (std::uint32_t axis : {0u, 5u, 9u}) {
    for (const auto& estimator : reference.estimators) {
      SCOPED_TRACE("axis " + std::to_string(axis) + " " + estimator.name);
      const auto& got = received[{axis, estimator.name}];
      ASSERT_EQ(got.size(), estimator.estimates.size());
      for (std::size_t k = 0; k < got.size(); ++k) {
        ASSERT_EQ(got[k].source_sequence_number(), k);
        ASSERT_EQ(got[k].velocity(), estimator.estimates[k].velocity) << k;
        ASSERT_EQ(got[k].acceleration(), estimator.estimates[k].acceleration) << k;
        ASSERT_EQ(got[k].position(), estimator.estimates[k].position) << k;
        ASSERT_EQ(got[k].status(), estimator.estimates[k].status) << k;
        ASSERT_DOUBLE_EQ(got[k].sample_time_s(), static_cast<double>(k) / 1000.0);
      }
    }
  }
  EXPECT_EQ(host_stats.batches, 6000u);
  EXPECT_EQ(host_stats.estimates, 18000u);
  EXPECT_EQ(host_stats.missing_batches + host_stats.duplicates + host_stats.invalid_batches, 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, PerPeriod, ::testing::Values("shm", "udp", "intraprocess"));

// Batches a faulty or foreign card might publish, injected on the events topic itself.
TEST(Injection, TheHostSurvivesBadBatchesFlagsThemAndRecovers) {
  const std::string yaml = test::dds_test_yaml(config_of("shm"));
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::vector<msg::Estimate> ts3;
  DdsContext subscriber_dds(config.dds, "test_subscriber", config.rate_hz);
  EstimateMonitor subscriber(subscriber_dds, false, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    const bool stale = (e.status() & status::kStale) != 0;  // a late write on a loaded machine
    if (!stale && std::string(e.estimator().data()) == "ts3") ts3.push_back(e);
  });
  DdsContext host_dds(config.dds, "test_host", config.rate_hz);
  EstimatorHost host(config, plugin, host_dds);
  DdsContext card_dds(config.dds, "test_injector", config.rate_hz);
  auto* writer = card_dds.create_writer(TopicKind::kEvents);
  ASSERT_TRUE(wait_for_matches(writer, 1, 10.0));
  ASSERT_TRUE(host.wait_for_writers(1, 10.0));
  ASSERT_TRUE(host.wait_for_estimate_readers(1, 10.0));
  ASSERT_TRUE(subscriber.wait_for_writers(1, 10.0));

  // A clean simulated stream, with faults spliced in.
  auto card = make_card(config.axes[0].card);
  std::vector<msg::EncoderEventBatch> batches;
  std::vector<TruthSample> truth;
  RawBatch raw;
  while (card->next(raw)) {
    batches.emplace_back();
    to_message(0, raw, card->properties(), batches.back());
    truth.push_back(*raw.truth);
  }
  std::vector<msg::EncoderEventBatch> wire;
  for (std::size_t k = 0; k < 1500; ++k) {
    if (k == 700 || k == 701) continue;  // a sequence gap
    wire.push_back(batches[k]);
    if (k == 500) wire.push_back(batches[k]);    // a duplicate
    if (k == 900) wire.push_back(batches[850]);  // an old batch arriving late
  }
  msg::EncoderEventBatch backwards = batches[1100];  // time going backwards
  backwards.sample_ticks(batches[1098].sample_ticks());
  backwards.event_count(0);
  msg::EncoderEventBatch widths = batches[1200];  // invalid register width
  widths.counter_bits(24);
  for (auto& b : wire) {
    if (b.sequence_number() == 1100) b = backwards;
    if (b.sequence_number() == 1200) b = widths;
  }
  for (const auto& b : wire) {
    ASSERT_TRUE(writer->write(const_cast<msg::EncoderEventBatch*>(&b)));
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!ts3.empty() && ts3.back().source_sequence_number() == 1499) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  const HostStats stats = host.stats();
  EXPECT_EQ(stats.duplicates, 1u);
  EXPECT_EQ(stats.out_of_order, 1u);
  EXPECT_EQ(stats.missing_batches, 2u);
  EXPECT_EQ(stats.invalid_batches, 1u);
  EXPECT_GE(stats.axis_resets, 2u);  // the gap and the backwards tick
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(ts3.size(), 1498u);  // one per accepted batch: 1500 - 2 lost
  std::map<std::uint64_t, std::uint32_t> status_of;
  for (const auto& e : ts3) {
    ASSERT_TRUE(std::isfinite(e.position()) && std::isfinite(e.velocity()) &&
                std::isfinite(e.acceleration()));
    status_of[e.source_sequence_number()] = e.status();
  }
  EXPECT_TRUE(status_of[702] & status::kSequenceGap);
  EXPECT_TRUE(status_of[1100] & status::kAxisReset);
  EXPECT_EQ(status_of[1200], status::kBadInput | status::kInvalidBatch);
  // Sane again afterwards: VALID, close to the truth.
  const msg::Estimate& last = ts3.back();
  EXPECT_EQ(last.status(), status::kValid);
  EXPECT_NEAR(last.velocity(), truth[1499].velocity_rad_s, 1.5);
  EXPECT_NEAR(last.position(), truth[1499].position_rad, 0.02);
}

}  // namespace
}  // namespace edgestamp
