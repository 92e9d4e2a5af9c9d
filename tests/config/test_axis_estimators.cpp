// Per-axis estimators and calibration files: an axis's own `estimators` replace the top-level
// list for it, {axis} names each axis's table, and no two estimators or axes share a table.
#include <gtest/gtest.h>

#include <string>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "expect_throw.hpp"

namespace edgestamp {
namespace {

const std::string kBase = R"(
card:
  lines: 100
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
)";

RuntimeConfig load(const std::string& yaml) {
  return load_runtime_config(ConfigNode::from_string(yaml, "axes.yaml"));
}

TEST(AxisEstimators, AnAxisListReplacesTheTopLevelOneForThatAxisOnly) {
  const RuntimeConfig config = load(kBase + R"(
axes:
  - {id: 0}
  - id: 7
    card: {lines: 125}
    estimators:
      - {name: ts, type: time_stamping, calibrate: true, calibration_file: "cal_{axis}.csv"}
      - {name: pll, type: pll}
)");
  ASSERT_EQ(config.axes.size(), 2u);
  ASSERT_EQ(config.axes[0].estimators.size(), 1u);
  EXPECT_EQ(config.axes[0].estimators[0].spec.name, "naive");
  ASSERT_EQ(config.axes[1].estimators.size(), 2u);
  EXPECT_EQ(config.axes[1].estimators[0].spec.name, "ts");
  EXPECT_EQ(config.axes[1].estimators[0].calibration_file, "cal_7.csv");
  // calibration_file is the host's: the plugin is not given it.
  for (const Parameter& p : config.axes[1].estimators[0].spec.parameters) {
    EXPECT_NE(p.key, "calibration_file");
  }
  EXPECT_EQ(card_properties(config.axes[1].card).counts_per_rev, 500.0);
  // An axis the configuration does not list gets the top-level estimators.
  EXPECT_EQ(estimators_of(config, 3).size(), 1u);
}

TEST(AxisEstimators, EveryAxisOfAnAxisCountGetsItsOwnTable) {
  const RuntimeConfig config = load(R"(
card:
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: ts, type: time_stamping, calibrate: true, calibration_file: "tables/{estimator}_{axis}.csv"}
axes: 3
)");
  ASSERT_EQ(config.axes.size(), 3u);
  EXPECT_EQ(config.axes[2].estimators[0].calibration_file, "tables/ts_2.csv");
  EXPECT_EQ(estimators_of(config, 9)[0].calibration_file, "tables/ts_9.csv");
}

TEST(AxisEstimators, TwoAxesSharingOneTableAreRefusedNamingBoth) {
  test::expect_throw<ConfigError>(
      [] {
        load(R"(
card:
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: ts, type: time_stamping, calibrate: true, calibration_file: cal.csv}
axes: 2
)");
      },
      {"axes.yaml:5: estimators[0].calibration_file: 'cal.csv' for estimator 'ts' of axis 1",
       "also written by estimator 'ts' of axis 0 (axes.yaml:5)", "{axis}"});
}

TEST(AxisEstimators, TwoEstimatorsOfOneAxisSharingOneTableAreRefused) {
  test::expect_throw<ConfigError>(
      [] {
        load(kBase + R"(
axes:
  - id: 0
    estimators:
      - {name: a, type: time_stamping, calibrate: true, calibration_file: "t_{axis}.csv"}
      - {name: b, type: time_stamping, calibrate: true, calibration_file: ./t_0.csv}
)");
      },
      {"'./t_0.csv' for estimator 'b' of axis 0", "also written by estimator 'a' of axis 0"});
}

TEST(AxisEstimators, CompareRefusesTwoScenariosWritingOneTable) {
  const std::string yaml = kBase + R"(
  - {name: ts, type: time_stamping, calibrate: true, calibration_file: cal.csv}
scenarios:
  - {name: slow}
  - {name: fast}
)";
  test::expect_throw<ConfigError>(
      [&] { load_compare_config(ConfigNode::from_string(yaml, "c.yaml")); },
      {"'cal.csv' for estimator 'ts' of scenario 'fast'", "scenario 'slow'"});
  // With {axis} (the scenario's name in compare) each has its own.
  std::string own = yaml;
  own.replace(own.find("cal.csv"), 7, "\"cal_{axis}.csv\"");
  const CompareConfig config = load_compare_config(ConfigNode::from_string(own, "c.yaml"));
  EXPECT_EQ(calibration_path(config.estimators[1], config.scenarios[1].name), "cal_fast.csv");
}

TEST(AxisEstimators, AnEmptyAxisListIsAnError) {
  test::expect_throw<ConfigError>([] { load(kBase + "axes:\n  - {id: 0, estimators: []}\n"); },
                                  {"axes.yaml", "estimators", "list at least one estimator"});
}

}  // namespace
}  // namespace edgestamp
