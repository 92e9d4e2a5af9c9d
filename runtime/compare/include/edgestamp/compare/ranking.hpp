// The ranking of a comparison. Per scenario, every estimator (a tuned one at its chosen
// variant) ordered by RMS velocity error; overall, by the geometric mean over the scenarios of
// each estimator's error ratio to the scenario's best. A ratio and not the error itself, so
// that a scenario with large errors everywhere (a fast sine, datasheet-maximum errors) does
// not decide the ranking alone; a geometric mean, so that being 2x worse in one scenario and
// 2x better in another cancels. The mean rank is shown next to it as a check that ignores
// magnitudes.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"

namespace edgestamp {

struct RankedEstimator {
  std::string estimator;     // the group: its name in the config
  std::string variant;       // the run that stands for it (== estimator unless tuned)
  std::string tuned;         // "key=value,..." chosen by the tuning; "" when not tuned
  bool at_grid_end = false;  // the choice is an end of its grid (tuning.hpp: at_grid_end)
  double rms_velocity = 0.0;
  double rms_acceleration = 0.0;
  std::size_t rank = 0;  // 1-based
  // rms / the lowest rms of the scenario (>= 1; inf when the best is 0 and this is not).
  double velocity_ratio = 1.0;
  double acceleration_ratio = 1.0;
};

struct ScenarioRanking {
  std::string scenario;
  std::vector<RankedEstimator> ranked;  // best first
};

struct OverallRanking {
  std::string estimator;
  std::size_t rank = 0;
  std::size_t scenarios = 0;  // scenarios it was ranked in
  double geomean_velocity_ratio = 1.0;
  double geomean_acceleration_ratio = 1.0;
  double mean_rank = 0.0;
  std::size_t wins = 0;  // scenarios where it ranked first
};

// Orders `candidates` by rms_velocity (ties: rms_acceleration, then the given order) and fills
// in rank and both ratios.
std::vector<RankedEstimator> rank_by_velocity(std::vector<RankedEstimator> candidates);

// Every group with a rankable variant (choose_variants); empty without a reference.
ScenarioRanking rank_scenario(const CompareConfig& config, const ScenarioRun& run);

// rank_scenario of every run that has a ranking (a reference), in run order.
std::vector<ScenarioRanking> rank_scenarios(const CompareConfig& config,
                                            const std::vector<ScenarioRun>& runs);

// Aggregates over the scenarios an estimator was ranked in. Ordered by the number of those
// scenarios (most first: an estimator missing from a hard scenario must not gain by it), then
// geometric-mean velocity ratio, then mean rank, then first appearance.
std::vector<OverallRanking> overall_ranking(const std::vector<ScenarioRanking>& scenarios);

void print_ranking(std::FILE* out, const std::vector<ScenarioRanking>& scenarios,
                   const std::vector<OverallRanking>& overall);

// ranking.csv:
//   scenario,rank,estimator,variant,tuned,rms_velocity,rms_acceleration,velocity_ratio,
//   acceleration_ratio,at_grid_end
// overall_ranking.csv:
//   rank,estimator,scenarios,geomean_velocity_ratio,geomean_acceleration_ratio,mean_rank,wins
void write_ranking(const std::filesystem::path& dir, const std::vector<ScenarioRanking>& scenarios,
                   const std::vector<OverallRanking>& overall);

}  // namespace edgestamp
