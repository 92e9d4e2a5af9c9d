// Issue 14, items 2 and 4. Names that become files and folders under `compare --out` are safe
// file names that cannot escape --out or replace a file of the tool; and a configuration that
// would take more memory than the documented limits (edgestamp/config/limits.hpp) is refused
// when it is read, with the limit in the message, instead of growing until the OOM killer.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/limits.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "expect_throw.hpp"

namespace edgestamp {
namespace {

using test::expect_throw;

CompareConfig load(const std::string& yaml) {
  return load_compare_config(ConfigNode::from_string(yaml, "my.yaml"));
}

// Line 2 is the card's duration, line 5 the estimator, line 7 the first scenario.
std::string with_scenario(const std::string& scenario_name,
                          const std::string& estimator_name = "ts") {
  return "card:\n"                                                       // 1
         "  duration_s: 0.05\n"                                          // 2
         "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"  // 3
         "estimators:\n"                                                 // 4
         "  - {name: " +
         estimator_name +
         ", type: time_stamping}\n"  // 5
         "scenarios:\n"              // 6
         "  - {name: " +
         scenario_name + "}\n";  // 7
}

TEST(OutputNames, ScenarioNamesThatEscapeOrClobberOutAreRefusedNamingTheKey) {
  const std::string at = "my.yaml:7: scenarios[0].name: ";
  // ".." wrote traces into the parent of --out, "." into --out itself.
  expect_throw<ConfigError>([] { load(with_scenario("'..'")); }, {at, "'..' is not a file name"});
  expect_throw<ConfigError>([] { load(with_scenario("'.'")); }, {at, "'.' is not a file name"});
  expect_throw<ConfigError>([] { load(with_scenario("''")); }, {at, "must not be empty"});
  expect_throw<ConfigError>([] { load(with_scenario("a/b")); },
                            {at, "'a/b' may only use letters, digits"});
  // The tool's own entries of --out, ignoring case: a folder named summary.csv would stop
  // summary.csv from being written, and one named plots would mix with the plots.
  for (const char* reserved : {"summary.csv", "Parameters.CSV", "ranking.csv",
                               "overall_ranking.csv", "tuning.csv", "plots"}) {
    expect_throw<ConfigError>([&] { load(with_scenario(reserved)); },
                              {at, "is a file or folder compare writes itself in --out"});
  }
  const std::string long_name(65, 'x');
  expect_throw<ConfigError>([&] { load(with_scenario(long_name)); },
                            {at, "is 65 characters long: a name becomes a file name, at most 64"});
  EXPECT_NO_THROW(load(with_scenario(std::string(64, 'x'))));
  EXPECT_NO_THROW(load(with_scenario("summary")));  // a folder beside summary.csv is fine
}

TEST(OutputNames, EstimatorNamesThatClobberTheToolsFilesAreRefusedNamingTheKey) {
  const std::string at = "my.yaml:5: estimators[0].name: ";
  // reference and edge_errors lost their traces to the tool's own files of the scenario.
  for (const char* reserved : {"reference", "edge_errors", "Reference"}) {
    expect_throw<ConfigError>([&] { load(with_scenario("s", reserved)); },
                              {at, "would write its trace to", "a file compare writes itself"});
  }
  // An empty name wrote ".csv"; "." and ".." name folders.
  expect_throw<ConfigError>([] { load(with_scenario("s", "''")); }, {at, "must not be empty"});
  expect_throw<ConfigError>([] { load(with_scenario("s", "'..'")); },
                            {at, "'..' is not a file name"});
  // The same rules hold for the DDS runtime, whose {estimator} makes calibration paths.
  expect_throw<ConfigError>(
      [] { load_runtime_config(ConfigNode::from_string(with_scenario("s", "'..'"), "my.yaml")); },
      {at, "'..' is not a file name"});
}

TEST(OutputNames, NamesWithNulOrNewlineAreShownEscapedOnOneLine) {
  // Double-quoted YAML makes a real NUL and a real newline; the message must show them, not
  // end at the NUL or break the line (expect_throw checks one line).
  std::string nul = with_scenario("s", "\"a\\0b\"");
  expect_throw<ConfigError>([&] { load(nul); }, {"estimators[0].name: 'a\\x00b' may only use"});
  expect_throw<ConfigError>([] { load(with_scenario("\"x\\ny\"")); },
                            {"scenarios[0].name: 'x\\x0ay' may only use"});
}

TEST(OutputNames, NamesDifferingOnlyInCaseAreRefused) {
  expect_throw<ConfigError>(
      [] {
        load(with_scenario("s") + "  - {name: S}\n");  // line 8
      },
      {"my.yaml:8: scenarios[1].name: scenario 'S' and scenario 's' differ only in case"});
  expect_throw<ConfigError>(
      [] {
        std::string yaml = with_scenario("s", "ts");
        yaml.insert(yaml.find("scenarios:"), "  - {name: TS, type: naive_difference}\n");
        load(yaml);
      },
      {"my.yaml:6: estimators[1].name: estimator 'TS' and estimator 'ts' differ only in case"});
}

TEST(OutputNames, SweepMadeNamesThatCollideOrAreTooLongAreRefusedAtTheSweep) {
  const std::string base =
      "card:\n"
      "  duration_s: 0.05\n"
      "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators:\n"
      "  - {name: ts, type: time_stamping}\n";
  // "a/b" and "a_b" are one file name after file_safe.
  expect_throw<ConfigError>(
      [&] { load(base + "sweep:\n  estimators.ts.note: [a/b, a_b]\n"); },
      {"my.yaml:7: sweep.estimators.ts.note: estimator 'ts[note=a_b]' and estimator "
       "'ts[note=a_b]' (my.yaml:5)",
       "would write one trace file"});
  expect_throw<ConfigError>([&] { load(base + "sweep:\n  card.note: [a/b, a_b]\n"); },
                            {"my.yaml:7: sweep.card.note: scenario 'note=a_b' and scenario "
                             "'note=a_b' would write one folder"});
  const std::string long_value(210, 'v');
  expect_throw<ConfigError>(
      [&] { load(base + "sweep:\n  estimators.ts.note: [" + long_value + "]\n"); },
      {"my.yaml:7: sweep.estimators.ts.note: estimator 'ts[note=vvv", "at most 200"});
}

TEST(ResourceLimits, ALongRunIsRefusedBeforeAnythingRunsWithTheLimitInTheMessage) {
  // duration_s: 1e9 grew compare's memory at 60-300 MB/s until the OOM killer.
  std::string yaml = with_scenario("s");
  yaml.replace(yaml.find("0.05"), 4, "1e9");
  expect_throw<ConfigError>([&] { load(yaml); },
                            {"my.yaml:2: card.duration_s: 1e+09 s at 1000 Hz is 1e+12 samples; "
                             "compare keeps every sample in memory until it has ranked them "
                             "(72 bytes each with 1 estimator), at most 2 GiB: 2.98e+07 "
                             "samples. Shorten the run"});
  // 1e300 s overflowed the conversion to an integer and ran 0 samples with exit 0.
  yaml.replace(yaml.find("1e9"), 3, "1e300");
  expect_throw<ConfigError>([&] { load(yaml); }, {"my.yaml:2: card.duration_s: 1e+300 s"});
}

TEST(ResourceLimits, ASimulatedCardBeyondItsClockOrBelowOneSampleIsRefused) {
  // The card itself, as `edgestamp card` and `run` build it: a live card may run for 1e9 s
  // (its memory is flat), but not beyond its int64 clock, and never for 0 samples.
  const auto card = [](const std::string& duration) {
    return "card:\n"
           "  duration_s: " +
           duration +
           "\n"
           "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n";
  };
  const auto make = [&](const std::string& duration) {
    const ConfigNode root = ConfigNode::from_string(card(duration), "card.yaml");
    make_card(root.child("card"));
  };
  EXPECT_NO_THROW(make("1e9"));
  expect_throw<ConfigError>([&] { make("1e300"); },
                            {"card.yaml:2: card.duration_s = 1e+300 s at 1000 Hz is 1e+303 samples",
                             "the card's clock counts at most 2^62 ticks"});
  expect_throw<ConfigError>([&] { make("1e-4"); },
                            {"card.yaml:2: card.duration_s = 0.0001 s at 1000 Hz is less than "
                             "one controller sample"});
}

TEST(ResourceLimits, AReplayOfMoreSamplesThanCompareKeepsIsRefusedAtTheKey) {
  // samples: 2^64 - 1 of a replay ran until the OOM killer.
  const std::string yaml =
      "card:\n"
      "  type: replay\n"
      "  events: /nonexistent/events.csv\n"
      "  clock_hz: 1000\n"
      "  rate_hz: 100\n"
      "  counts_per_rev: 400\n"
      "  samples: 18446744073709551615\n"  // 7
      "estimators:\n"
      "  - {name: ts, type: time_stamping}\n";
  expect_throw<ConfigError>([&] { load(yaml); },
                            {"my.yaml:7: card.samples: samples 18446744073709551615 is 1.84e+19 "
                             "samples; compare keeps every sample"});
}

TEST(ResourceLimits, AHugeSweepIsRefusedBeforeItIsExpanded) {
  std::string values;
  for (int i = 1; i <= 1000; ++i) values += (i > 1 ? "," : "") + std::to_string(i);
  const std::string base =
      "card:\n"
      "  duration_s: 0.05\n"
      "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators:\n"
      "  - {name: ts, type: time_stamping}\n";
  const auto start = std::chrono::steady_clock::now();
  // 10^6 card points: 10^6 scenarios were built (gigabytes) before anything ran.
  expect_throw<ConfigError>(
      [&] {
        load(base + "sweep:\n  card.lines: [" + values + "]\n  card.fifo_depth: [" + values +
             "]\n");
      },
      {"my.yaml:7: sweep.card.lines: 1 scenarios over 1000000 card sweep points make more than "
       "10000 scenarios"});
  expect_throw<ConfigError>(
      [&] {
        load(base + "tune:\n  estimators.ts.skip: [" + values + "]\n  estimators.ts.note: [" +
             values + "]\n");
      },
      {"my.yaml:7: tune.estimators.ts.skip: ", "are 1000000 estimators: at most 1000"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  // Scenarios that fit one by one but not together: 100 of 10^6 samples.
  std::string hundred;
  for (int i = 1; i <= 100; ++i) hundred += (i > 1 ? "," : "") + std::to_string(i);
  std::string long_runs = base;
  long_runs.replace(long_runs.find("0.05"), 4, "1000");
  expect_throw<ConfigError>([&] { load(long_runs + "sweep:\n  card.lines: [" + hundred + "]\n"); },
                            {"my.yaml:7: sweep.card.lines: 100 scenarios with 1 estimator keep "
                             "6.71 GiB of traces in memory until they are ranked: at most 2 GiB"});
}

TEST(ResourceLimits, TooManyAxesAreRefusedWithTheFrameBound) {
  const std::string base =
      "card:\n"
      "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators:\n"
      "  - {name: ts, type: time_stamping}\n";
  const auto runtime = [](const std::string& yaml) {
    load_runtime_config(ConfigNode::from_string(yaml, "my.yaml"));
  };
  // axes: 4096 grew the node's memory until the OOM killer.
  expect_throw<ConfigError>([&] { runtime(base + "axes: 4096\n"); },
                            {"my.yaml:5: axes: 4096 axes: at most 1024 (an EncoderEventFrame "
                             "holds 1024"});
  EXPECT_NO_THROW(runtime(base + "axes: 1024\n"));
  // per_axis: 1024 axes x 5 estimators are more instances than the estimates topic holds.
  std::string five = base;
  for (int i = 1; i < 5; ++i) {
    five += "  - {name: e" + std::to_string(i) + ", type: naive_difference}\n";
  }
  expect_throw<ConfigError>(
      [&] { runtime(five + "axes: 1024\ndds: {samples: per_axis}\n"); },
      {"my.yaml:9: axes: 1024 axes with 5120 estimators in all are as many instances of the "
       "estimates topic (dds.samples: per_axis): at most 4096"});
  EXPECT_NO_THROW(runtime(five + "axes: 1024\ndds: {samples: per_period}\n"));
  // Simulated encoders keep 32 bytes per line: 10^7 lines on 1024 axes would be 320 GB.
  std::string fine = base;
  fine.insert(fine.find("  profile"), "  lines: 10000000\n");
  expect_throw<ConfigError>([&] { runtime(fine + "axes: 64\n"); },
                            {"my.yaml:6: axes: 64 simulated encoders keep 19532 MiB of edge "
                             "tables (32 bytes per line): at most 1024 MiB"});
  EXPECT_EQ(limits::kMaxAxes, 1024u);
}

}  // namespace
}  // namespace edgestamp
