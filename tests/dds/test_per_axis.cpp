// Per-axis estimators and learned state over DDS: each axis runs its own estimators and keeps
// its own calibration table; a replayed card of any resolution gives what compare computes.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/sim/event_log.hpp"
#include "in_process_nodes.hpp"
#include "pipeline_fixture.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string dds_section(int domain) {
  return "dds:\n  domain_id: " + std::to_string(domain) +
         "\n  transport: intraprocess\n  events: {depth: 4000}\n  estimates: {depth: 8000}\n";
}

TEST(PerAxis, TwoAxesWithTheirOwnEstimatorsLearnAndSaveTwoTables) {
  const test::TempDir dir;
  const std::string table = (dir.path() / "cal_{axis}.csv").string();
  const std::string yaml = R"(
card:
  lines: 100
  duration_s: 3
  errors: {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15, seed: 3}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
axes:
  - id: 0
    estimators:
      - {name: naive, type: naive_difference}
      - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
                           table + R"("}
  - id: 1
    card: {lines: 125, errors: {seed: 4}}
    estimators:
      - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
                           table + R"("}
      - {name: pll, type: pll}
)" + dds_section(test::unique_domain_id());
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "axes.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::pair<std::uint32_t, std::string>, std::size_t> received;
  {
    test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if ((e.status() & status::kStale) == 0) ++received[{e.axis(), e.estimator().data()}];
    });
    ASSERT_TRUE(nodes.matched());
    const CardNodeStats stats = test::run_card_and_wait(nodes, 2);
    ASSERT_EQ(stats.batches, 6000u);
    EXPECT_FALSE(fs::exists(dir.path() / "cal_0.csv")) << "nothing written while running";
    EXPECT_EQ(nodes.host.save_learned_state(), 2u);
    EXPECT_EQ(nodes.host.stats().state_refused, 0u);
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    // Each axis ran exactly its own estimators.
    using Key = std::pair<std::uint32_t, std::string>;
    EXPECT_EQ(received, (std::map<Key, std::size_t>{{{0, "naive"}, 3000},
                                                    {{0, "ts0_cal"}, 3000},
                                                    {{1, "ts0_cal"}, 3000},
                                                    {{1, "pll"}, 3000}}));
  }
  const std::string axis0 = contents(dir.path() / "cal_0.csv");
  const std::string axis1 = contents(dir.path() / "cal_1.csv");
  EXPECT_NE(axis0.find("counts_per_rev 400\n"), std::string::npos) << axis0.substr(0, 80);
  EXPECT_NE(axis1.find("counts_per_rev 500\n"), std::string::npos) << axis1.substr(0, 80);
  EXPECT_FALSE(fs::exists(dir.path() / "cal_0.csv.tmp"));

  // A restarted host loads each table into its own axis; a table given to the wrong axis
  // (another counts_per_rev) is refused at start-up naming the file, and kept.
  fs::rename(dir.path() / "cal_0.csv", dir.path() / "swap");
  fs::rename(dir.path() / "cal_1.csv", dir.path() / "cal_0.csv");
  fs::rename(dir.path() / "swap", dir.path() / "cal_1.csv");
  try {
    test::InProcessNodes swapped(config, plugin, [](const msg::Estimate&) {});
    ADD_FAILURE() << "a table of another counts_per_rev was accepted";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((dir.path() / "cal_0.csv").string()), std::string::npos) << message;
    EXPECT_NE(message.find("counts_per_rev 500, this axis has 400"), std::string::npos) << message;
  }
  EXPECT_EQ(contents(dir.path() / "cal_0.csv"), axis1);
}

TEST(PerAxis, AHostThatReceivedNoBatchWritesNoTable) {
  const test::TempDir dir;
  const std::string yaml = R"(
card:
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts0_cal, type: time_stamping, calibrate: true, calibration_file: ")" +
                           (dir.path() / "cal_{axis}.csv").string() + R"("}
axes: 2
)" + dds_section(test::unique_domain_id());
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "idle.yaml"));
  DdsContext dds(config.dds, "idle_host", config.rate_hz);
  EstimatorHost host(config, PluginLibrary::open(EDGESTAMP_PLUGIN_PATH), dds);
  EXPECT_EQ(host.save_learned_state(), 0u);
  EXPECT_TRUE(fs::is_empty(dir.path())) << "validation and an idle host write nothing";
}

// A replayed card of 500 counts per revolution (not the 400 the host once assumed): over DDS
// exactly what compare computes from the same log.
TEST(PerAxis, AReplayCardOfAnyResolutionGivesWhatCompareComputes) {
  const test::TempDir dir;
  const std::string events = (dir.path() / "events.csv").string();
  RecordedLog log;
  {
    const std::string recorder = R"(
lines: 125
duration_s: 2
errors: {seed: 9}
profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
)";
    auto card = make_card(ConfigNode::from_string(recorder, "recorder.yaml"));
    log = record_event_log(*card, events, "");
  }
  ASSERT_GT(log.events, 900u);  // 4 strokes of pi rad at 500 counts per revolution
  ASSERT_EQ(log.replay.counts_per_rev, 500.0);
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "card:\n  type: replay\n  events: \"" << events
       << "\"\n  clock_hz: " << log.replay.clock_hz
       << "\n  counts_per_rev: " << log.replay.counts_per_rev
       << "\n  rate_hz: " << log.replay.rate_hz
       << "\n  first_sample_ticks: " << log.replay.first_sample_ticks
       << "\n  initial_count: " << log.replay.initial_count << "\n  samples: 2000\n"
       << "estimators:\n"
          "  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}\n"
          "  - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true}\n"
          "  - {name: pll, type: pll, order: 3, bandwidth_hz: 10}\n"
       << dds_section(test::unique_domain_id());
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml.str(), "r.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::string, std::vector<msg::Estimate>> received;
  {
    test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if ((e.status() & status::kStale) == 0) received[e.estimator().data()].push_back(e);
    });
    ASSERT_TRUE(nodes.matched());
    ASSERT_EQ(test::run_card_and_wait(nodes, 3).batches, 2000u);
  }
  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml.str(), "r.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  std::lock_guard<std::mutex> lock(mutex);
  test::expect_same_as_compare(received, reference);
}

// The host's real-time path: with a ChainBuilder, a new card's estimators are built on the
// builder's thread; the listener holds the axis, flagged STARTING, until they are ready, and
// then gives exactly the estimates of an axis whose chain was there from the start.
class BuiltOffTheListener : public test::PipelineFixture {};

TEST_F(BuiltOffTheListener, ANewCardIsHeldStartingThenEstimatesAsIfBuiltInline) {
  ChainBuilder builder;
  AxisPipeline pipeline(0, config_.estimators, *plugin_);
  pipeline.use_builder(&builder);
  std::size_t k = 0;
  for (; k < batches_.size(); ++k) {
    ASSERT_EQ(pipeline.process(batches_[k], stats_, out_), 2u);
    if ((out_[0].status() & status::kStarting) == 0) break;
    EXPECT_EQ(out_[0].status() & status::kValid, 0u);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a controller period
  }
  ASSERT_GT(k, 0u) << "the first batch cannot have a chain yet";
  ASSERT_LT(k, 200u) << "the chain took more than 200 periods to build";
  EXPECT_EQ(stats_.starting_batches, k);
  // From batch k on, the same numbers as a pipeline that built its chain inline at batch k.
  AxisPipeline inline_built(0, config_.estimators, *plugin_);
  HostStats inline_stats;
  std::vector<msg::Estimate> expected;
  ASSERT_EQ(inline_built.process(batches_[k], inline_stats, expected), 2u);
  for (std::size_t j = k;;) {
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_EQ(out_[i].velocity(), expected[i].velocity()) << j;
      ASSERT_EQ(out_[i].position(), expected[i].position()) << j;
      ASSERT_EQ(out_[i].status(), expected[i].status()) << j;
    }
    if (++j == batches_.size()) break;
    pipeline.process(batches_[j], stats_, out_);
    inline_built.process(batches_[j], inline_stats, expected);
  }
}

TEST_F(BuiltOffTheListener, ARefusedCardIsRefusedWithoutAskingAgain) {
  // Calibration needs a whole number of counts per revolution: the plugin refuses this card.
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(
      test::pipeline_config() + "  - {name: cal, type: time_stamping, calibrate: true}\n",
      "test.yaml"));
  ChainBuilder builder;
  AxisPipeline pipeline(0, config.estimators, *plugin_);
  pipeline.use_builder(&builder);
  bool refused = false;
  for (std::size_t k = 0; k < 300; ++k) {
    msg::EncoderEventBatch b = batches_[k];
    b.counts_per_rev(400.5);
    ASSERT_EQ(pipeline.process(b, stats_, out_), 3u);
    const bool invalid = (out_[2].status() & status::kInvalidBatch) != 0;
    if (refused) {
      ASSERT_TRUE(invalid) << k << ": asked the builder again";
    }
    refused = refused || invalid;
    ASSERT_TRUE(invalid || (out_[2].status() & status::kStarting) != 0) << k;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(refused);
  EXPECT_EQ(stats_.starting_batches + stats_.invalid_batches, 300u);
}

}  // namespace
}  // namespace edgestamp
