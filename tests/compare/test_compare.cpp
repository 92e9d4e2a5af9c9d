// `compare` end to end: configs in, numbers out, through the loaded plugin.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_report.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/sim/event_log.hpp"
#include "expect_error.hpp"
#include "file_text.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<PluginLibrary> plugin() {
  static auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  return library;
}

std::vector<ScenarioRun> run_all(const std::string& yaml) {
  const CompareConfig config = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  std::vector<ScenarioRun> runs;
  for (const ScenarioEntry& s : config.scenarios)
    runs.push_back(run_scenario(s, config, *plugin()));
  return runs;
}

const EstimatorRun& estimator(const ScenarioRun& run, const std::string& name) {
  for (const EstimatorRun& e : run.estimators) {
    if (e.name == name) return e;
  }
  throw std::runtime_error("no estimator " + name);
}

const char* kSine = R"(
card:
  lines: 100
  duration_s: 4
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 7}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
)";

TEST(Compare, IdealEncoderErrorsAreAtTheTimeStampQuantizationLevel) {
  // Constant acceleration on an ideal encoder: an order-2 fit is exact but for the 50 ns
  // latch, which is at most one tick late; a 1 GHz clock must shrink the error ~20x.
  const auto run_with = [](const std::string& clock) {
    return run_all(R"(
card:
  lines: 1000
  clock_hz: )" + clock +
                   R"(
  duration_s: 2
  errors: {cycle_deg: 0, pulse_width_deg: 0, phase_deg: 0}
  profile: {type: constant_acceleration, acceleration_rad_s2: 3, initial_velocity_rad_s: 2}
estimators:
  - {name: ts, type: time_stamping, events: 8, order: 2}
)")[0];
  };
  const ScenarioRun slow_clock = run_with("20e6");
  const ScenarioRun fast_clock = run_with("1e9");
  const auto& coarse = estimator(slow_clock, "ts").metrics;
  const auto& fine = estimator(fast_clock, "ts").metrics;
  // One 50 ns tick at v <= 8 rad/s is 4e-7 rad; the fit averages it over 8 events.
  EXPECT_LT(coarse.rms[0], 4e-7);
  EXPECT_LT(coarse.rms[1], 1e-3);  // measured 2.6e-4 rad/s; 5.1e-6 at 1 GHz
  EXPECT_LT(fine.rms[1], coarse.rms[1] / 10.0);
  EXPECT_LT(fine.rms[2], coarse.rms[2] / 10.0);
}

TEST(Compare, TheCardsErrorModelIsWhatTimeStampingFilters) {
  // With the datasheet-typical errors, skip 3 (same edge of the same channel) beats skip 0.
  const ScenarioRun run = run_all(kSine)[0];
  EXPECT_LT(estimator(run, "ts3").metrics.rms[1], 0.6 * estimator(run, "ts").metrics.rms[1]);
  EXPECT_LT(estimator(run, "ts").metrics.rms[1], 0.1 * estimator(run, "naive").metrics.rms[1]);
}

TEST(Compare, HardwareSkipEqualsSoftwareSkipBitForBit) {
  const ScenarioRun software = run_all(kSine)[0];
  std::string hardware_card = kSine;
  hardware_card.insert(hardware_card.find("  profile:"),
                       "  hardware_skip: {skip: 3, registers: 5}\n");
  const ScenarioRun card_skip = run_all(hardware_card)[0];
  const auto& a = estimator(software, "ts3").estimates;
  const auto& b = estimator(card_skip, "ts").estimates;  // skip 0 in the host, 3 on the card
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].position, b[k].position) << "sample " << k;
    ASSERT_EQ(a[k].velocity, b[k].velocity) << "sample " << k;
    ASSERT_EQ(a[k].acceleration, b[k].acceleration) << "sample " << k;
    ASSERT_EQ(a[k].status, b[k].status) << "sample " << k;
  }
  EXPECT_EQ(b.back().skip, 3u);
}

TEST(Compare, ReplayOfARecordedRunReproducesItsEstimatesBitForBit) {
  const test::TempDir temp;
  const fs::path& dir = temp.path();
  const auto root = ConfigNode::from_string(kSine, "test.yaml");
  auto card = make_card(root.child("card"));
  const RecordedLog log =
      record_event_log(*card, (dir / "events.csv").string(), (dir / "truth.csv").string());
  EXPECT_GT(log.events, 1000u);

  const std::string replay_card = std::string(R"(
card:
  type: replay
  events: )") + (dir / "events.csv").string() +
                                  R"(
  truth: )" + (dir / "truth.csv").string() +
                                  R"(
  clock_hz: 20e6
  rate_hz: 1000
  counts_per_rev: 400
  samples: )" + std::to_string(log.replay.samples) +
                                  R"(
  initial_count: )" + std::to_string(log.replay.initial_count) +
                                  R"(
  initial_position_rad: )" + std::to_string(log.replay.initial_position_rad) +
                                  R"(
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
)";
  const ScenarioRun original = run_all(kSine)[0];
  const ScenarioRun replayed = run_all(replay_card)[0];
  ASSERT_TRUE(replayed.has_reference);
  for (const char* name : {"naive", "ts", "ts3"}) {
    const auto& a = estimator(original, name).estimates;
    const auto& b = estimator(replayed, name).estimates;
    ASSERT_EQ(a.size(), b.size()) << name;
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].velocity, b[k].velocity) << name << " sample " << k;
      ASSERT_EQ(a[k].acceleration, b[k].acceleration) << name << " sample " << k;
      ASSERT_NEAR(a[k].position, b[k].position, 1e-12) << name << " sample " << k;
    }
    EXPECT_DOUBLE_EQ(estimator(original, name).metrics.rms[1],
                     estimator(replayed, name).metrics.rms[1]);
  }
}

TEST(Compare, RegisterWrapOffsetsChangeNothing) {
  const ScenarioRun plain = run_all(kSine)[0];
  for (const char* registers :
       {"  counter_bits: 16\n  timestamp_bits: 16\n  counter_offset: 65500\n"
        "  timestamp_offset: 65000\n",
        "  counter_offset: 4294967240\n  timestamp_offset: 4294960000\n"}) {
    std::string yaml = kSine;
    yaml.insert(yaml.find("  profile:"), registers);
    const ScenarioRun wrapped = run_all(yaml)[0];
    for (const char* name : {"naive", "ts", "ts3"}) {
      const auto& a = estimator(plain, name).estimates;
      const auto& b = estimator(wrapped, name).estimates;
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].velocity, b[k].velocity) << name << " sample " << k;
        ASSERT_EQ(a[k].acceleration, b[k].acceleration) << name << " sample " << k;
        ASSERT_NEAR(a[k].position, b[k].position, 1e-9) << name << " sample " << k;
        ASSERT_EQ(a[k].status, b[k].status) << name << " sample " << k;
      }
    }
  }
}

TEST(Compare, SameConfigAndSeedGiveByteIdenticalCsvs) {
  const std::string yaml = std::string(kSine) + "sweep:\n  estimators.ts.skip: [0, 2]\n";
  const CompareConfig config = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const test::TempDir first_dir;
  const test::TempDir second_dir;
  const fs::path& first = first_dir.path();
  const fs::path& second = second_dir.path();
  for (const fs::path& dir : {first, second}) {
    std::vector<ScenarioRun> runs;
    for (const ScenarioEntry& s : config.scenarios)
      runs.push_back(run_scenario(s, config, *plugin()));
    write_results(dir.string(), config, runs);
  }
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(first)) {
    if (!entry.is_regular_file()) continue;
    const fs::path twin = second / fs::relative(entry.path(), first);
    EXPECT_EQ(test::file_text(entry.path()), test::file_text(twin)) << entry.path();
    ++files;
  }
  // summary, parameters, ranking, overall_ranking; 4 estimators; reference, edge_errors
  EXPECT_EQ(files, 4u + 4u + 2u);
  const std::string summary = test::file_text(first / "summary.csv");
  EXPECT_EQ(summary.substr(0, summary.find('\n')),
            "scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,"
            "max_position,max_velocity,max_acceleration");
  EXPECT_NE(summary.find("default,ts[skip=2],4000,"), std::string::npos) << summary;
  const std::string trace = test::file_text(first / "default" / "ts[skip=2].csv");
  EXPECT_EQ(trace.substr(0, trace.find('\n')),
            "sample,t,position,velocity,acceleration,status,skip");
}

TEST(Compare, DifferentSeedsGiveDifferentEncoders) {
  std::string other = kSine;
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  EXPECT_NE(estimator(run_all(kSine)[0], "ts").metrics.rms[1],
            estimator(run_all(other)[0], "ts").metrics.rms[1]);
}

}  // namespace
}  // namespace edgestamp

namespace edgestamp {
namespace {

// Every configuration mistake is one line naming the file, the line and the key.
std::string config_error(const std::string& yaml) {
  return test::error_message([&] { run_all(yaml); });
}

TEST(CompareConfig, MistakesNameTheFileLineAndKey) {
  const std::string card = "card:\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n";
  const std::string ts = "estimators:\n  - {name: ts, type: time_stamping}\n";
  const struct {
    std::string yaml;
    std::string expected;
  } cases[] = {
      {card + ts + "colour: blue\n", "test.yaml:5: colour: unknown key"},
      {"card:\n  lines: -4\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n" + ts,
       "test.yaml:2: card.lines: -4 is out of range"},
      {"card:\n  rate_hz: fast\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n" + ts,
       "test.yaml:2: card.rate_hz: 'fast' is not a finite number"},
      {"card:\n  rate_hz: .nan\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n" + ts,
       "card.rate_hz: '.nan' is not a finite number"},
      {"card:\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: -1}\n" + ts,
       "card.profile.frequency_hz"},
      {"card:\n  profile: {type: spiral}\n" + ts, "card.profile.type: 'spiral' is not one of"},
      {card + "estimators:\n  - {name: ts, type: time_stamping, order: 9}\n",
       "test.yaml:4: estimator 'ts' (time_stamping): key 'order' = 9 is out of range"},
      {card + "estimators:\n  - {name: k, type: kalman}\n", "unknown strategy 'kalman'"},
      {card + ts + "sweep:\n  estimators.pll.bandwidth_hz: [1, 2]\n",
       "test.yaml:6: sweep.estimators.pll.bandwidth_hz: no estimator named 'pll'"},
      {card + ts + "baseline: naive\n", "baseline: no estimator named 'naive'"},
      {card + ts + "  - {name: ts, type: naive_difference}\n", "estimator 'ts' is defined twice"},
      {"card: [1\n", "test.yaml:2: invalid YAML"},
      {card, "estimators: missing (required)"},
  };
  for (const auto& c : cases) {
    const std::string message = config_error(c.yaml);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(CompareConfig, ScenariosAndSweepsExpandAsACartesianProduct) {
  const CompareConfig config = load_compare_config(ConfigNode::from_string(R"(
card:
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping}
scenarios:
  - {name: slow, card: {profile: {frequency_hz: 0.5}}}
  - {name: fast}
sweep:
  card.profile.amplitude_rad: [pi/16, 1]
  estimators.ts.skip: [0, 3]
  estimators.ts.events: [5, 8]
)",
                                                                           "test.yaml"));
  ASSERT_EQ(config.scenarios.size(), 4u);
  EXPECT_EQ(config.scenarios[0].name, "slow,amplitude_rad=pi_16");
  EXPECT_EQ(config.scenarios[3].name, "fast,amplitude_rad=1");
  ASSERT_EQ(config.estimators.size(), 5u);  // naive + 2 x 2
  EXPECT_EQ(config.estimators[1].spec.name, "ts[skip=0,events=5]");
  EXPECT_EQ(config.estimators[4].spec.name, "ts[skip=3,events=8]");
  EXPECT_EQ(config.baseline, "naive");
  // The slow scenario keeps its own frequency under the amplitude sweep.
  const ConfigNode profile = config.scenarios[0].card.child("profile");
  EXPECT_DOUBLE_EQ(profile.number("frequency_hz"), 0.5);
  EXPECT_NEAR(profile.number("amplitude_rad"), M_PI / 16.0, 1e-15);
  EXPECT_DOUBLE_EQ(config.scenarios[3].card.child("profile").number("frequency_hz"), 1.0);
}

}  // namespace
}  // namespace edgestamp
