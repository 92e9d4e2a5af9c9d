#include "edgestamp/compare/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "edgestamp/compare/output_files.hpp"
#include "edgestamp/compare/tuning.hpp"
#include "report_io.hpp"

namespace edgestamp {

namespace {

// x / best, where both are RMS errors (>= 0) and best is the smallest of them.
double ratio_to_best(double x, double best) {
  if (best > 0.0) return x / best;
  return x == 0.0 ? 1.0 : std::numeric_limits<double>::infinity();
}

// The acceleration ratio has no scale when the best acceleration error is exactly 0: an
// order-2 PLL, which reports no acceleration, is exact on a constant velocity, and every
// estimator that does estimate it would be "inf" times worse. Undefined (NaN) there, left
// out of the overall mean.
double acceleration_ratio_to_best(double x, double best) {
  return best > 0.0 ? x / best : std::numeric_limits<double>::quiet_NaN();
}

std::string ratio_text(double ratio) {
  if (std::isnan(ratio)) return "n/a";
  return std::isfinite(ratio) ? format("%.2f", ratio) : std::string("inf");
}

}  // namespace

std::vector<RankedEstimator> rank_by_velocity(std::vector<RankedEstimator> candidates) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const RankedEstimator& a, const RankedEstimator& b) {
                     if (a.rms_velocity != b.rms_velocity) return a.rms_velocity < b.rms_velocity;
                     return a.rms_acceleration < b.rms_acceleration;
                   });
  if (candidates.empty()) return candidates;
  const double best_velocity = candidates.front().rms_velocity;
  double best_acceleration = candidates.front().rms_acceleration;
  for (const RankedEstimator& c : candidates) {
    best_acceleration = std::min(best_acceleration, c.rms_acceleration);
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    RankedEstimator& c = candidates[i];
    c.rank = i + 1;
    c.velocity_ratio = ratio_to_best(c.rms_velocity, best_velocity);
    c.acceleration_ratio = acceleration_ratio_to_best(c.rms_acceleration, best_acceleration);
  }
  return candidates;
}

ScenarioRanking rank_scenario(const CompareConfig& config, const ScenarioRun& run) {
  std::vector<RankedEstimator> candidates;
  for (const GroupChoice& choice : choose_variants(config, run)) {
    if (choice.chosen == kNoVariant) continue;
    const EstimatorEntry& entry = config.estimators[choice.chosen];
    const ErrorMetrics& m = run.estimators[choice.chosen].metrics;
    RankedEstimator r;
    r.estimator = choice.group;
    r.variant = entry.spec.name;
    r.tuned = tuned_text(entry);
    r.at_grid_end = at_grid_end(config, choice);
    r.rms_velocity = m.rms[1];
    r.rms_acceleration = m.rms[2];
    candidates.push_back(std::move(r));
  }
  return {run.name, rank_by_velocity(std::move(candidates))};
}

std::vector<ScenarioRanking> rank_scenarios(const CompareConfig& config,
                                            const std::vector<ScenarioRun>& runs) {
  std::vector<ScenarioRanking> rankings;
  for (const ScenarioRun& run : runs) {
    ScenarioRanking r = rank_scenario(config, run);
    if (!r.ranked.empty()) rankings.push_back(std::move(r));
  }
  return rankings;
}

std::vector<OverallRanking> overall_ranking(const std::vector<ScenarioRanking>& scenarios) {
  struct Sums {
    std::size_t first_seen = 0;
    std::size_t count = 0;
    double log_velocity = 0.0;
    double log_acceleration = 0.0;
    std::size_t acceleration_count = 0;  // scenarios with an acceleration ratio
    double rank = 0.0;
    std::size_t wins = 0;
  };
  std::map<std::string, Sums> sums;
  for (const ScenarioRanking& s : scenarios) {
    for (const RankedEstimator& r : s.ranked) {
      const auto [it, inserted] = sums.try_emplace(r.estimator);
      if (inserted) it->second.first_seen = sums.size();
      Sums& sum = it->second;
      ++sum.count;
      // log(inf) = inf propagates: never best is worse than any finite ratio.
      sum.log_velocity += std::log(r.velocity_ratio);
      if (!std::isnan(r.acceleration_ratio)) {
        sum.log_acceleration += std::log(r.acceleration_ratio);
        ++sum.acceleration_count;
      }
      sum.rank += static_cast<double>(r.rank);
      sum.wins += r.rank == 1 ? 1 : 0;
    }
  }
  std::vector<std::pair<std::size_t, OverallRanking>> rows;
  for (const auto& [name, sum] : sums) {
    const auto n = static_cast<double>(sum.count);
    const double acceleration =
        sum.acceleration_count > 0
            ? std::exp(sum.log_acceleration / static_cast<double>(sum.acceleration_count))
            : std::numeric_limits<double>::quiet_NaN();
    rows.push_back({sum.first_seen,
                    {name, 0, sum.count, std::exp(sum.log_velocity / n), acceleration, sum.rank / n,
                     sum.wins}});
  }
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    const OverallRanking& x = a.second;
    const OverallRanking& y = b.second;
    if (x.scenarios != y.scenarios) return x.scenarios > y.scenarios;
    if (x.geomean_velocity_ratio != y.geomean_velocity_ratio) {
      return x.geomean_velocity_ratio < y.geomean_velocity_ratio;
    }
    if (x.mean_rank != y.mean_rank) return x.mean_rank < y.mean_rank;
    return a.first < b.first;
  });
  std::vector<OverallRanking> out;
  for (auto& [first_seen, row] : rows) {
    row.rank = out.size() + 1;
    out.push_back(std::move(row));
  }
  return out;
}

void print_ranking(std::FILE* out, const std::vector<ScenarioRanking>& scenarios,
                   const std::vector<OverallRanking>& overall) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back(
      {"scenario", "rank", "estimator", "tuned", "rms vel", "rms acc", "vel/best", "acc/best"});
  rows.push_back({"", "", "", "", "[rad/s]", "[rad/s2]", "", ""});
  for (const ScenarioRanking& s : scenarios) {
    for (const RankedEstimator& r : s.ranked) {
      rows.push_back({r.rank == 1 ? s.scenario : "", std::to_string(r.rank), r.estimator,
                      r.tuned.empty() ? "-" : r.tuned + (r.at_grid_end ? "*" : ""),
                      format("%.3e", r.rms_velocity), format("%.3e", r.rms_acceleration),
                      ratio_text(r.velocity_ratio), ratio_text(r.acceleration_ratio)});
    }
  }
  bool any_tuned = false;
  bool any_at_end = false;
  for (const ScenarioRanking& s : scenarios) {
    for (const RankedEstimator& r : s.ranked) {
      any_tuned |= !r.tuned.empty();
      any_at_end |= r.at_grid_end;
    }
  }
  if (!any_tuned) {
    for (auto& row : rows) row.erase(row.begin() + 3);  // a column of dashes says nothing
  }
  std::fprintf(out,
               "Ranking per scenario by RMS velocity error (tuned estimators at their best "
               "grid value; x/best: ratio to the scenario's lowest error)\n");
  print_aligned(out, rows, any_tuned ? 4 : 3);
  if (any_at_end) {
    std::fprintf(out, "* an end of its tune grid: the best value may lie beyond it\n");
  }

  rows.clear();
  rows.push_back({"rank", "estimator", "scenarios", "vel/best", "acc/best", "mean rank", "wins"});
  rows.push_back({"", "", "", "(geomean)", "(geomean)", "", ""});
  for (const OverallRanking& o : overall) {
    rows.push_back({std::to_string(o.rank), o.estimator, std::to_string(o.scenarios),
                    ratio_text(o.geomean_velocity_ratio), ratio_text(o.geomean_acceleration_ratio),
                    format("%.2f", o.mean_rank), std::to_string(o.wins)});
  }
  std::fprintf(out,
               "\nOverall ranking: geometric mean over the scenarios of the RMS velocity "
               "error's ratio to each scenario's best\n");
  print_aligned(out, rows, 2);
}

void write_ranking(const std::filesystem::path& dir, const std::vector<ScenarioRanking>& scenarios,
                   const std::vector<OverallRanking>& overall) {
  File ranking(dir / output::kRanking);
  ranking.line(
      "scenario,rank,estimator,variant,tuned,rms_velocity,rms_acceleration,velocity_ratio,"
      "acceleration_ratio,at_grid_end");
  for (const ScenarioRanking& s : scenarios) {
    for (const RankedEstimator& r : s.ranked) {
      ranking.line(field(s.scenario) + "," + std::to_string(r.rank) + "," + field(r.estimator) +
                   "," + field(r.variant) + "," + field(r.tuned) + "," + number(r.rms_velocity) +
                   "," + number(r.rms_acceleration) + "," + number(r.velocity_ratio) + "," +
                   number(r.acceleration_ratio) + "," + (r.at_grid_end ? "1" : "0"));
    }
  }
  ranking.close();

  File totals(dir / output::kOverallRanking);
  totals.line(
      "rank,estimator,scenarios,geomean_velocity_ratio,geomean_acceleration_ratio,mean_rank,wins");
  for (const OverallRanking& o : overall) {
    totals.line(std::to_string(o.rank) + "," + field(o.estimator) + "," +
                std::to_string(o.scenarios) + "," + number(o.geomean_velocity_ratio) + "," +
                number(o.geomean_acceleration_ratio) + "," + number(o.mean_rank) + "," +
                std::to_string(o.wins));
  }
  totals.close();
}

}  // namespace edgestamp
