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
#include "edgestamp/config/encoder_identity.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "edgestamp/sim/event_log.hpp"
#include "file_text.hpp"
#include "in_process_nodes.hpp"
#include "pipeline_fixture.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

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
  const std::string axis0 = test::file_text(dir.path() / "cal_0.csv");
  const std::string axis1 = test::file_text(dir.path() / "cal_1.csv");
  EXPECT_NE(axis0.find("counts_per_rev 400\n"), std::string::npos) << axis0.substr(0, 80);
  EXPECT_NE(axis1.find("counts_per_rev 500\n"), std::string::npos) << axis1.substr(0, 80);
  EXPECT_FALSE(fs::exists(dir.path() / "cal_0.csv.tmp"));

  // A restarted host loads each table into its own axis; a table given to the wrong axis
  // is refused at start-up naming the file and both axes, and kept.
  fs::rename(dir.path() / "cal_0.csv", dir.path() / "swap");
  fs::rename(dir.path() / "cal_1.csv", dir.path() / "cal_0.csv");
  fs::rename(dir.path() / "swap", dir.path() / "cal_1.csv");
  try {
    test::InProcessNodes swapped(config, plugin, [](const msg::Estimate&) {});
    ADD_FAILURE() << "a table of another counts_per_rev was accepted";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((dir.path() / "cal_0.csv").string()), std::string::npos) << message;
    EXPECT_NE(message.find(": line 2: written for axis 1, this is axis 0"), std::string::npos)
        << message;
  }
  EXPECT_EQ(test::file_text(dir.path() / "cal_0.csv"), axis1);
}

// Axes of the same resolution (the case of issue 14: axis 1 loaded axis 0's table and
// published wrong numbers flagged VALID|CALIBRATED): the table is bound to the axis and to the
// encoder's identity from its card section, so only the encoder that learned it loads it.
TEST(PerAxis, ATableIsLoadedOnlyByTheAxisAndEncoderItWasLearnedOn) {
  const test::TempDir dir;
  const auto yaml = [&](const std::string& seed0) {
    return R"(
card:
  lines: 100
  duration_s: 2
  errors: {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15, seed: )" +
           seed0 + R"(}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
           (dir.path() / "cal_{axis}.csv").string() + R"("}
axes:
  - {id: 0}
  - {id: 1, card: {errors: {seed: 4}}}
)" + dds_section(test::unique_domain_id());
  };
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml("3"), "a.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  // Axis 0 learns, as the host does: its card, its estimators, its owner.
  {
    const AxisEntry& axis = config.axes[0];
    const auto card = make_card(axis.card);
    const EstimatorConfig& e = axis.estimators[0];
    std::vector<std::unique_ptr<Estimator>> estimators;
    estimators.push_back(plugin->create(e.spec.name, e.spec.strategy,
                                        estimator_axis(card->properties()), e.spec.parameters));
    AxisChain chain(card->properties(), std::move(estimators));
    std::vector<Estimate> estimates(1);
    RawBatch batch;
    while (card->next(batch)) chain.update(raw_sample(batch), estimates);
    ASSERT_EQ(
        save_learned_state(
            chain, {{e.calibration_file,
                     {"0", e.spec.name, e.spec.strategy, 400.0, encoder_identity(axis.card)}}}),
        1u);
  }
  const fs::path table0 = dir.path() / "cal_0.csv";
  const fs::path table1 = dir.path() / "cal_1.csv";
  const std::string learned = test::file_text(table0);
  const auto host_start_error = [&](const RuntimeConfig& c) -> std::string {
    try {
      DdsContext dds(c.dds, "binding_host", c.rate_hz);
      EstimatorHost host(c, plugin, dds);
      return "";
    } catch (const Error& e) {
      return e.what();
    }
  };
  EXPECT_EQ(host_start_error(config), "") << "axis 0 must load its own table";
  // Axis 1 given axis 0's table: same counts_per_rev, refused at start-up, kept.
  fs::copy_file(table0, table1);
  EXPECT_EQ(host_start_error(config),
            table1.string() + ": line 2: written for axis 0, this is axis 1");
  EXPECT_EQ(test::file_text(table1), learned);
  fs::remove(table1);
  // Axis 0 with another disc (its seed changed in the configuration): refused, kept.
  const RuntimeConfig reseeded = load_runtime_config(ConfigNode::from_string(yaml("5"), "a.yaml"));
  const std::string error = host_start_error(reseeded);
  EXPECT_EQ(error.rfind(table0.string() + ": line 6: encoder fingerprint ", 0), 0u) << error;
  EXPECT_NE(error.find("(card.errors.seed 3 -> 5)"), std::string::npos) << error;
  EXPECT_EQ(test::file_text(table0), learned);
  EXPECT_FALSE(fs::exists(table1));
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
