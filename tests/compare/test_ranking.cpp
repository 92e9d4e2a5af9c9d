// Issue 7: `tune` keeps each scenario's best grid value, the ranking follows the RMS errors,
// the overall aggregate is the geometric mean of the ratios to each scenario's best, and a bad
// tune key is one located line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_report.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/compare/ranking.hpp"
#include "edgestamp/compare/tuning.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "expect_error.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

struct Compared {
  CompareConfig config;
  std::vector<ScenarioRun> runs;
};

Compared run_all(const std::string& yaml) {
  static const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  Compared c{load_compare_config(ConfigNode::from_string(yaml, "test.yaml")), {}};
  for (const ScenarioEntry& s : c.config.scenarios) {
    c.runs.push_back(run_scenario(s, c.config, *plugin));
  }
  return c;
}

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The paper's A = pi/2, 1 Hz sine at typical errors, where skip 3 beats skip 0 by > 40 %
// (test_paper_experiment.cpp); short, with a second scenario where skip 0 wins (pi/16).
const char* kTuned = R"(
warmup_s: 0.5
card:
  duration_s: 2.5
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2}
scenarios:
  - {name: half_pi, card: {profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}}}
  - {name: small, card: {profile: {type: sine, amplitude_rad: pi/16, frequency_hz: 1}}}
tune:
  estimators.ts.skip: [0, 3, 10]
)";

TEST(Tuning, KeepsTheGridValueWithTheLowestRmsVelocityErrorPerScenario) {
  const Compared c = run_all(kTuned);
  ASSERT_EQ(c.config.estimators.size(), 4u);  // naive + 3 grid points, all of one group
  EXPECT_EQ(estimator_groups(c.config), (std::vector<std::string>{"naive", "ts"}));
  const std::vector<ScenarioRanking> rankings = rank_scenarios(c.config, c.runs);
  ASSERT_EQ(rankings.size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    // The ranked ts is the argmin of the grid, and the grid points really differ.
    double lowest = std::numeric_limits<double>::infinity();
    double highest = 0.0;
    for (std::size_t i = 1; i < 4; ++i) {
      lowest = std::min(lowest, c.runs[s].estimators[i].metrics.rms[1]);
      highest = std::max(highest, c.runs[s].estimators[i].metrics.rms[1]);
    }
    const RankedEstimator& ts = rankings[s].ranked.front();
    EXPECT_EQ(ts.estimator, "ts");
    EXPECT_EQ(ts.rms_velocity, lowest);
    EXPECT_GT(highest, 1.5 * lowest);
  }
  // Skip pays off at large amplitude only: the choice depends on the scenario.
  EXPECT_EQ(rankings[0].ranked.front().tuned, "skip=3");
  EXPECT_EQ(rankings[0].ranked.front().variant, "ts[skip=3]");
  EXPECT_EQ(rankings[1].ranked.front().tuned, "skip=0");
}

TEST(Tuning, ABaselineMayNameATunedEstimator) {
  const Compared c = run_all(std::string(kTuned) + "baseline: ts\n");
  EXPECT_EQ(c.config.baseline, "ts");
  EXPECT_EQ(resolve_estimator(c.config, c.runs[0], "ts"), 2u);  // ts[skip=3]
  EXPECT_EQ(resolve_estimator(c.config, c.runs[1], "ts"), 1u);  // ts[skip=0]
  EXPECT_EQ(resolve_estimator(c.config, c.runs[0], "ts[skip=10]"), 3u);
}

RankedEstimator candidate(const std::string& name, double velocity, double acceleration) {
  RankedEstimator r;
  r.estimator = name;
  r.rms_velocity = velocity;
  r.rms_acceleration = acceleration;
  return r;
}

TEST(Ranking, OrderFollowsRmsVelocityWithAccelerationBreakingTies) {
  const auto ranked = rank_by_velocity({candidate("a", 0.4, 1.0), candidate("b", 0.1, 8.0),
                                        candidate("c", 0.4, 0.5), candidate("d", 0.2, 2.0)});
  ASSERT_EQ(ranked.size(), 4u);
  const char* expected[] = {"b", "d", "c", "a"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(ranked[i].estimator, expected[i]);
    EXPECT_EQ(ranked[i].rank, i + 1);
    EXPECT_DOUBLE_EQ(ranked[i].velocity_ratio, ranked[i].rms_velocity / 0.1);
    // Acceleration ratios are to the lowest acceleration error, not to the velocity winner's.
    EXPECT_DOUBLE_EQ(ranked[i].acceleration_ratio, ranked[i].rms_acceleration / 0.5);
  }
}

TEST(Ranking, AZeroBestErrorGivesAnInfiniteRatioToEveryoneElse) {
  const auto ranked = rank_by_velocity({candidate("a", 0.3, 1.0), candidate("b", 0.0, 1.0)});
  EXPECT_EQ(ranked[0].velocity_ratio, 1.0);
  EXPECT_TRUE(std::isinf(ranked[1].velocity_ratio));
}

// An order-2 PLL reports no acceleration and is exact on a constant velocity: no scale for
// the others' acceleration errors there, so no ratio, and the overall mean is over the rest.
TEST(Ranking, AZeroBestAccelerationErrorLeavesTheRatioUndefinedAndOutOfTheMean) {
  const std::vector<ScenarioRanking> scenarios = {
      {"constant", rank_by_velocity({candidate("pll", 0.2, 0.0), candidate("kf", 0.1, 3.0)})},
      {"sine", rank_by_velocity({candidate("pll", 0.2, 8.0), candidate("kf", 0.1, 2.0)})}};
  for (const RankedEstimator& r : scenarios[0].ranked) {
    EXPECT_TRUE(std::isnan(r.acceleration_ratio)) << r.estimator;
  }
  const std::vector<OverallRanking> overall = overall_ranking(scenarios);
  ASSERT_EQ(overall.size(), 2u);
  EXPECT_EQ(overall[0].estimator, "kf");
  EXPECT_DOUBLE_EQ(overall[0].geomean_acceleration_ratio, 1.0);
  EXPECT_DOUBLE_EQ(overall[1].geomean_acceleration_ratio, 4.0);  // the sine only
  EXPECT_EQ(overall[1].scenarios, 2u);
}

TEST(Ranking, OverallIsTheGeometricMeanOfRatiosToEachScenariosBest) {
  // Scenario 1: a best, b 4x worse, c 2x. Scenario 2: b best, a 2x, c 8x (errors 100x larger,
  // which must not matter). Scenario 3: only a and b, b best, a 2x.
  const std::vector<ScenarioRanking> scenarios = {
      {"one",
       rank_by_velocity({candidate("a", 0.1, 1), candidate("b", 0.4, 1), candidate("c", 0.2, 4)})},
      {"two",
       rank_by_velocity({candidate("a", 20, 6), candidate("b", 10, 3), candidate("c", 80, 3)})},
      {"three", rank_by_velocity({candidate("a", 2, 1), candidate("b", 1, 2)})}};
  const std::vector<OverallRanking> overall = overall_ranking(scenarios);
  ASSERT_EQ(overall.size(), 3u);
  // a: (1 * 2 * 2)^(1/3) = 1.587; b: (4 * 1 * 1)^(1/3) = 1.587: tie on the geometric mean,
  // broken by the mean rank (a: 1, 2, 2 -> 5/3; b: 3, 1, 1 -> 5/3) and then by order of
  // appearance. c is in two scenarios only and goes last although its ratios (2, 8) are not.
  EXPECT_EQ(overall[0].estimator, "a");
  EXPECT_EQ(overall[1].estimator, "b");
  EXPECT_EQ(overall[2].estimator, "c");
  EXPECT_NEAR(overall[0].geomean_velocity_ratio, std::cbrt(4.0), 1e-12);
  EXPECT_NEAR(overall[1].geomean_velocity_ratio, std::cbrt(4.0), 1e-12);
  EXPECT_NEAR(overall[2].geomean_velocity_ratio, 4.0, 1e-12);  // sqrt(2 * 8)
  EXPECT_NEAR(overall[0].geomean_acceleration_ratio, std::cbrt(1.0 * 2.0 * 1.0), 1e-12);
  EXPECT_NEAR(overall[2].geomean_acceleration_ratio, 2.0, 1e-12);  // sqrt(4 * 1)
  EXPECT_DOUBLE_EQ(overall[0].mean_rank, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(overall[2].mean_rank, 2.5);
  EXPECT_EQ(overall[0].wins, 1u);
  EXPECT_EQ(overall[1].wins, 2u);
  EXPECT_EQ(overall[2].scenarios, 2u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(overall[i].rank, i + 1);
}

std::string config_error(const std::string& yaml) {
  return test::error_message([&] { run_all(yaml); });
}

TEST(TuneConfig, BadKeysNameTheFileLineAndKey) {
  const std::string head =
      "card:\n  duration_s: 0.05\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators:\n  - {name: ts, type: time_stamping}\n";  // lines 1-5
  const struct {
    std::string tail;
    std::string expected;
  } cases[] = {
      {"tune:\n  card.lines: [100, 200]\n",
       "test.yaml:7: tune.card.lines: tune keys are estimators.<name>.<key>"},
      {"tune:\n  estimators.pll.bandwidth_hz: [1, 2]\n",
       "test.yaml:7: tune.estimators.pll.bandwidth_hz: no estimator named 'pll'"},
      {"tune:\n  estimators.ts: [1, 2]\n", "test.yaml:7: tune.estimators.ts: tune keys are"},
      {"tune:\n  estimators.ts.type: [naive_difference]\n",
       "test.yaml:7: tune.estimators.ts.type: 'type' names the estimator"},
      {"tune:\n  estimators.ts.skip: []\n", "tune.estimators.ts.skip: a tune needs at least one"},
      {"tune:\n  estimators.ts.skip: 3\n", "test.yaml:7: tune.estimators.ts.skip: expected a list"},
      {"tune:\n  estimators.ts.skip:\n    - 1\n    - 2\n    - 1\n",
       "test.yaml:10: tune.estimators.ts.skip[2]: '1' is listed twice"},
      {"sweep:\n  estimators.ts.skip: [0, 3]\ntune:\n  estimators.ts.skip: [1, 2]\n",
       "test.yaml:9: tune.estimators.ts.skip: is also in sweep"},
      // Keys and values the plugin refuses: located at the tune list, not at the estimator.
      {"tune:\n  estimators.ts.bogus: [1, 2]\n",
       "test.yaml:7: tune.estimators.ts.bogus: estimator 'ts[bogus=1]' (time_stamping): unknown "
       "key 'bogus'"},
      {"tune:\n  estimators.ts.skip: [0, -1]\n",
       "test.yaml:7: tune.estimators.ts.skip: estimator 'ts[skip=-1]' (time_stamping): key "
       "'skip' = -1"},
      {"tune:\n  estimators.ts.skip: [0, 1]\ntraces: some\n", "test.yaml:8: traces: 'some'"},
  };
  for (const auto& c : cases) {
    const std::string message = config_error(head + c.tail);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(TuneConfig, TheCliRefusesABadTuneWithExitCodeTwoAndOneLine) {
  const test::TempDir temp;
  const std::string path = temp.write(
      "bad.yaml",
      "card:\n  duration_s: 0.05\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators:\n  - {name: ts, type: time_stamping}\ntune:\n  estimators.ts.skipp: [1, 2]\n");
  const test::CliRun run =
      test::run_cli(EDGESTAMP_CLI_PATH, "compare --no-plots --out " +
                                            test::shell_quoted((temp.path() / "out").string()) +
                                            " " + test::shell_quoted(path));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
  EXPECT_NE(run.err.find(path + ":7: tune.estimators.ts.skipp: "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("unknown key 'skipp'"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(temp.path() / "out" / "ranking.csv"));
}

TEST(RankingCsv, HeadersRowsAndTracesOfTheRankedVariantsOnly) {
  const Compared c = run_all(std::string(kTuned) + "traces: ranked\n");
  const test::TempDir temp;
  const fs::path& dir = temp.path();
  write_results(dir.string(), c.config, c.runs);

  const auto ranking = lines_of(dir / "ranking.csv");
  ASSERT_EQ(ranking.size(), 1u + 2u * 2u);
  EXPECT_EQ(ranking[0],
            "scenario,rank,estimator,variant,tuned,rms_velocity,rms_acceleration,velocity_ratio,"
            "acceleration_ratio,at_grid_end");
  EXPECT_EQ(ranking[1].rfind("half_pi,1,ts,ts[skip=3],skip=3,", 0), 0u) << ranking[1];
  EXPECT_EQ(ranking[1].back(), '0');  // 3 is inside the grid [0, 3, 10]
  EXPECT_EQ(ranking[2].rfind("half_pi,2,naive,naive,,", 0), 0u) << ranking[2];
  EXPECT_EQ(ranking[3].rfind("small,1,ts,ts[skip=0],skip=0,", 0), 0u) << ranking[3];
  EXPECT_EQ(ranking[3].back(), '1');  // 0 is the grid's first value

  const auto overall = lines_of(dir / "overall_ranking.csv");
  ASSERT_EQ(overall.size(), 3u);
  EXPECT_EQ(overall[0],
            "rank,estimator,scenarios,geomean_velocity_ratio,geomean_acceleration_ratio,mean_rank,"
            "wins");
  EXPECT_EQ(overall[1].rfind("1,ts,2,1,", 0), 0u) << overall[1];

  const auto tuning = lines_of(dir / "tuning.csv");
  ASSERT_EQ(tuning.size(), 1u + 2u * 3u);  // 2 scenarios x 3 grid points x 1 key
  EXPECT_EQ(tuning[0], "scenario,estimator,variant,key,value,rms_velocity,rms_acceleration,chosen");
  EXPECT_EQ(tuning[2].rfind("half_pi,ts,ts[skip=3],skip,3,", 0), 0u) << tuning[2];
  EXPECT_EQ(tuning[2].back(), '1');
  EXPECT_EQ(tuning[1].back(), '0');

  // Traces: the chosen grid point only, with the skip in effect in the last column.
  EXPECT_TRUE(fs::exists(dir / "half_pi" / "ts[skip=3].csv"));
  EXPECT_FALSE(fs::exists(dir / "half_pi" / "ts[skip=0].csv"));
  EXPECT_TRUE(fs::exists(dir / "small" / "ts[skip=0].csv"));
  const auto trace = lines_of(dir / "half_pi" / "ts[skip=3].csv");
  EXPECT_EQ(trace[0], "sample,t,position,velocity,acceleration,status,skip");
  EXPECT_EQ(trace.back().substr(trace.back().rfind(',') + 1), "3");
  const auto reference = lines_of(dir / "half_pi" / "reference.csv");
  EXPECT_EQ(reference[1].back(), ',');  // no skip for the reference

  // The simulator's true edge errors, one row per edge of a revolution.
  const auto edges = lines_of(dir / "half_pi" / "edge_errors.csv");
  const sim::EncoderModel model(100, {3.0, 7.0, 2.0, 0.0, 1});
  ASSERT_EQ(edges.size(), 1u + 400u);
  EXPECT_EQ(edges[0], "edge,true_offset_counts");
  for (std::size_t e = 0; e < 400; ++e) {
    const std::string& row = edges[e + 1];
    EXPECT_EQ(row.substr(0, row.find(',')), std::to_string(e));
    EXPECT_EQ(std::stod(row.substr(row.find(',') + 1)), model.edge_offsets_counts()[e]) << row;
  }
}

}  // namespace
}  // namespace edgestamp
