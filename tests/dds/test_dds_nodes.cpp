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

  test::FreshEstimates received;
  test::InProcessNodes nodes(config, plugin, received.callback());
  ASSERT_TRUE(nodes.matched());

  const CardNodeStats stats = run_card(nodes);
  ASSERT_EQ(stats.batches, 2000u);

  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  const HostStats host_stats = nodes.host.stats();
  test::expect_same_as_compare(received.of_axis(0), reference);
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

  test::FreshEstimates received;
  test::InProcessNodes nodes(config, plugin, received.callback());
  ASSERT_TRUE(nodes.matched());

  const CardNodeStats stats = run_card(nodes);
  ASSERT_EQ(stats.frames, 2000u);
  ASSERT_EQ(stats.batches, 3u * 2000u);

  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  const HostStats host_stats = nodes.host.stats();
  for (std::uint32_t axis : {0u, 5u, 9u}) {
    const test::FreshEstimates::ByEstimator of_axis = received.of_axis(axis);
    for (const auto& estimator : reference.estimators) {
      SCOPED_TRACE("axis " + std::to_string(axis) + " " + estimator.name);
      const auto found = of_axis.find(estimator.name);
      ASSERT_NE(found, of_axis.end());
      const auto& got = found->second;
      ASSERT_EQ(got.size(), estimator.estimates.size());
      for (std::size_t k = 0; k < got.size(); ++k) {
        ASSERT_EQ(got[k].source_sequence_number(), k);
        ASSERT_EQ(got[k].velocity(), estimator.estimates[k].velocity) << k;
        ASSERT_EQ(got[k].acceleration(), estimator.estimates[k].acceleration) << k;
        ASSERT_EQ(got[k].position(), estimator.estimates[k].position) << k;
        // LATE is the one difference timing may make (tests/dds/test_late.cpp).
        const bool late = (got[k].status() & status::kLate) != 0;
        ASSERT_EQ(got[k].status(),
                  late ? (estimator.estimates[k].status | status::kLate) & ~status::kValid
                       : estimator.estimates[k].status)
            << k;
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
  // About bad batches, not time: the injector writes 1500 batches as fast as it can, and a
  // host slowed by a sanitizer may take the last one more than 2 periods after it was
  // published (LATE, legitimately). No watchdog and no LATE here.
  test::DdsTestConfig c = config_of("shm");
  c.stale_after_periods = 0.0;
  const std::string yaml = test::dds_test_yaml(c);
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

// A card that stalls and then replays its backlog (as `edgestamp card` did before it skipped
// stalls): the old samples are flagged LATE by the host, not VALID, and the monitor's table
// shows their age next to a rate that looks healthy.
TEST(OldSamples, ABacklogIsFlaggedLateAndTheMonitorShowsItsAge) {
  test::DdsTestConfig c = config_of("shm");
  c.estimators = {"naive", "ts3"};
  // LATE past 20 periods (20 ms), not the default 2: a host slowed by a sanitizer on a busy
  // machine took over 2 ms for every sample (all 400 LATE); the burst is 100 ms deep.
  c.stale_after_periods = 20;
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::string, std::vector<msg::Estimate>> received;
  DdsContext monitor_dds(config.dds, "test_monitor", config.rate_hz);
  EstimateMonitor monitor(monitor_dds, false, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if ((e.status() & status::kStale) == 0) received[e.estimator().data()].push_back(e);
  });
  DdsContext host_dds(config.dds, "test_host", config.rate_hz);
  EstimatorHost host(config, plugin, host_dds);
  DdsContext card_dds(config.dds, "test_replaying_card", config.rate_hz);
  auto* writer = card_dds.create_writer(TopicKind::kEvents);
  ASSERT_TRUE(wait_for_matches(writer, 1, 10.0));
  ASSERT_TRUE(host.wait_for_writers(1, 10.0));
  ASSERT_TRUE(host.wait_for_estimate_readers(1, 10.0));
  ASSERT_TRUE(monitor.wait_for_writers(1, 10.0));

  auto card = make_card(config.axes[0].card);
  RawBatch raw;
  msg::EncoderEventBatch batch;
  const auto publish = [&] {
    ASSERT_TRUE(card->next(raw));
    to_message(0, raw, card->properties(), batch);
    batch.publish_time_ns(steady_now_ns());
    ASSERT_TRUE(writer->write(&batch));
  };
  // 1 kHz for 200 periods, a stall of 100 ms, its 100 periods in a burst, 1 kHz again.
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::microseconds(1000);
  for (int k = 0; k < 400; ++k) {
    if (k < 200 || k >= 300) std::this_thread::sleep_until(start + period * k);
    if (k == 200) std::this_thread::sleep_until(start + period * 300);
    publish();
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (monitor.received() < 800 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::vector<MonitorRow> rows = monitor.take_window(1.0);
  const HostStats stats = host.stats();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(rows.size(), 2u);
  for (const MonitorRow& row : rows) {
    SCOPED_TRACE(row.estimator);
    const auto& got = received[row.estimator];
    ASSERT_EQ(got.size(), 400u);
    // The burst's samples were 100 ms down to 0 ms old: all but the last twenty (and any other
    // the machine delayed past 20 ms) LATE, and VALID cleared on every one.
    std::size_t late_in_burst = 0, late = 0;
    for (const msg::Estimate& e : got) {
      if ((e.status() & status::kLate) == 0) continue;
      ++late;
      EXPECT_EQ(e.status() & status::kValid, 0u) << e.source_sequence_number();
      if (e.source_sequence_number() >= 200 && e.source_sequence_number() < 300) ++late_in_burst;
    }
    EXPECT_GE(late_in_burst, 75u);
    EXPECT_EQ(row.late, late);
    EXPECT_LT(row.late, 400u) << "paced samples are fresh";
    EXPECT_GE(row.age_max_ms, 90.0);
    EXPECT_LT(row.age_max_ms, 1000.0);
    EXPECT_LT(row.age_p50_ms, row.age_max_ms);
    EXPECT_GE(row.age_newest_ms, 0.0);
  }
  EXPECT_EQ(stats.late, rows[0].late);  // counted per batch: one per estimator here
  const std::string table = format_monitor(rows);
  EXPECT_NE(table.find("age max"), std::string::npos) << table;
  EXPECT_NE(table.find("LATE"), std::string::npos) << table;
}

// Two card nodes configured with the same axis both publish it: the host says so once, on
// stderr, and counts the axis; a card that is replaced (a restart: a new writer after the old
// one went quiet) is not two cards.
class TwoCards : public ::testing::TestWithParam<std::string> {};

TEST_P(TwoCards, PublishingOneAxisGiveOneWarningAndACount) {
  test::DdsTestConfig c = config_of("shm");
  c.estimators = {"naive"};
  c.samples = GetParam();
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  DdsContext host_dds(config.dds, "test_host", config.rate_hz);
  EstimatorHost host(config, plugin, host_dds);
  DdsContext first_dds(config.dds, "test_card_1", config.rate_hz);
  CardNode first(config, first_dds);
  DdsContext second_dds(config.dds, "test_card_2", config.rate_hz);
  CardNode second(config, second_dds);
  ASSERT_TRUE(first.wait_for_readers(1, 10.0));
  ASSERT_TRUE(second.wait_for_readers(1, 10.0));
  ASSERT_TRUE(host.wait_for_writers(2, 10.0));
  const std::atomic<bool> never{false};

  ::testing::internal::CaptureStderr();
  // One after the other: the second takes over from the first, quiet by then.
  first.run(never, 200, true);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  second.run(never, 200, true);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const HostStats one_after_the_other = host.stats();
  // Side by side.
  std::thread side([&] { first.run(never, 300, true); });
  second.run(never, 300, true);
  side.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::string err = ::testing::internal::GetCapturedStderr();
  const HostStats stats = host.stats();

  EXPECT_EQ(one_after_the_other.axes_with_two_cards, 0u);
  EXPECT_EQ(stats.axes_with_two_cards, 1u);
  const std::string warning = "edgestamp: warning: axis 0 is published by two cards (writer ";
  const std::size_t at = err.find(warning);
  ASSERT_NE(at, std::string::npos) << err;
  EXPECT_EQ(err.find(warning, at + 1), std::string::npos) << "once per axis: " << err;
  const std::string line = err.substr(at, err.find('\n', at) - at);
  EXPECT_NE(line.find("); their batches are counted as out of order"), std::string::npos) << line;
  EXPECT_GT(stats.duplicates + stats.out_of_order, 0u);
}

INSTANTIATE_TEST_SUITE_P(Layouts, TwoCards, ::testing::Values("per_axis", "per_period"));

}  // namespace
}  // namespace edgestamp
