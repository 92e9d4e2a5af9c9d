#include "compare_limits.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <string_view>

#include "edgestamp/compare/output_files.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/limits.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/estimator.hpp"

namespace edgestamp {

namespace {

std::string gib(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g GiB", bytes / double(std::uint64_t{1} << 30));
  return text;
}

bool is_reserved(const std::string& file, const auto& reserved) {
  for (std::string_view name : reserved) {
    if (folded(file) == name) return true;
  }
  return false;
}

std::string listed(const auto& names) {
  std::string out;
  for (std::string_view name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

}  // namespace

std::string count_text(std::uint64_t n) {
  return n == UINT64_MAX ? "more than 2^64" : std::to_string(n);
}

std::string scenario_name_problem(const std::string& name, std::size_t max_length) {
  std::string problem = file_name_problem(name, max_length);
  if (problem.empty() && is_reserved(name, output::kTopLevel)) {
    problem = in_quotes(name) + " is a file or folder compare writes itself in --out (" +
              listed(output::kTopLevel) + ", compared ignoring case): choose another name";
  }
  return problem;
}

std::string estimator_name_problem(const std::string& name, std::size_t max_length) {
  std::string problem = file_name_problem(name, max_length);
  if (problem.empty() &&
      is_reserved(name + std::string(output::kTraceExtension), output::kScenarioFiles)) {
    problem = in_quotes(name) + " would write its trace to " + name +
              std::string(output::kTraceExtension) + ", a file compare writes itself (" +
              listed(output::kScenarioFiles) + ", compared ignoring case): choose another name";
  }
  return problem;
}

double compare_bytes_per_sample(std::size_t estimators) {
  return double(sizeof(double) + sizeof(TruthSample) + estimators * sizeof(Estimate));
}

double max_compare_samples(std::size_t estimators) {
  return std::floor(double(limits::kMaxCompareTraceBytes) / compare_bytes_per_sample(estimators));
}

// Sweep-made names are file_safe, so different values can make one name ("a/b", "a_b").
void check_estimator_names(const std::vector<EstimatorEntry>& estimators) {
  std::map<std::string, const EstimatorEntry*> seen;  // folded name -> first
  for (const EstimatorEntry& e : estimators) {
    const std::string where = e.key_locations.empty() ? e.location : e.key_locations.front().second;
    if (!e.key_locations.empty()) {
      if (const std::string problem =
              estimator_name_problem(e.spec.name, limits::kMaxGeneratedNameLength);
          !problem.empty()) {
        throw ConfigError(where + "estimator " + problem);
      }
    }
    const auto [it, added] = seen.emplace(folded(e.spec.name), &e);
    if (!added) {
      throw ConfigError(where + "estimator " + in_quotes(e.spec.name) + " and estimator " +
                        in_quotes(it->second->spec.name) + " (" +
                        it->second->location.substr(0, it->second->location.size() - 2) +
                        ") would write one trace file; rename one");
    }
  }
}

// Sweep-made names are file_safe, so different values can make one name ("a/b", "a_b").
void check_scenarios(const CompareConfig& config, const std::string& sweep_location) {
  std::map<std::string, std::string> seen;
  for (const ScenarioEntry& s : config.scenarios) {
    const auto [it, added] = seen.emplace(folded(s.name), s.name);
    if (!added) {
      throw ConfigError(sweep_location + "scenario " + in_quotes(s.name) + " and scenario " +
                        in_quotes(it->second) + " would write one folder; rename one");
    }
  }
  const std::size_t estimators = config.estimators.size();
  const double bytes_per_sample = compare_bytes_per_sample(estimators);
  const double max_bytes = double(limits::kMaxCompareTraceBytes);
  const double max_samples = max_compare_samples(estimators);
  double total = 0.0;
  for (const ScenarioEntry& s : config.scenarios) {
    const CardSize size = card_size(s.card);
    total += double(size.edge_table_bytes);
    if (!size.samples) continue;  // a replay through its last event: run_scenario checks it
    if (*size.samples > max_samples) {
      char text[320];
      std::snprintf(text, sizeof text,
                    "%s is %.3g samples; compare keeps every sample in memory until it has "
                    "ranked them (%.0f bytes each with %zu estimator%s), at most %s: %.3g "
                    "samples. Shorten the run",
                    size.what.c_str(), *size.samples, bytes_per_sample, estimators,
                    estimators == 1 ? "" : "s", gib(max_bytes).c_str(), max_samples);
      const bool named = config.scenarios.size() > 1;
      s.card.fail_at(size.key, (named ? "scenario " + in_quotes(s.name) + ": " : "") + text);
    }
    total += *size.samples * bytes_per_sample;
  }
  if (total > max_bytes) {
    throw ConfigError(sweep_location + std::to_string(config.scenarios.size()) +
                      " scenarios with " + std::to_string(estimators) +
                      (estimators == 1 ? " estimator keep " : " estimators keep ") + gib(total) +
                      " of traces in memory until they are ranked: at most " + gib(max_bytes) +
                      "; fewer scenarios, estimators or samples");
  }
}

}  // namespace edgestamp
