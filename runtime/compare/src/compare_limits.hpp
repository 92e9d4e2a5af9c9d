// Checks of a `compare` configuration that protect the output folder and the memory:
// names that become files and folders under --out, and the resource limits of
// edgestamp/config/limits.hpp. Internal to the compare layer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"

namespace edgestamp {

// "more than 2^64" for a saturated count, else the number.
std::string count_text(std::uint64_t n);

// Why `name` cannot be a scenario's folder in --out (file_name_problem, or one of the tool's
// own entries there: output::kTopLevel, ignoring case); empty when it can.
std::string scenario_name_problem(const std::string& name, std::size_t max_length);

// Why `name` cannot be an estimator's trace <scenario>/<name>.csv (file_name_problem, or one
// of the tool's files there: output::kScenarioFiles, ignoring case); empty when it can.
std::string estimator_name_problem(const std::string& name, std::size_t max_length);

// The estimators after a sweep or tune: made names checked for length, and no two may write
// one trace (ignoring case). Throws ConfigError at the sweep key that made the name.
void check_estimator_names(const std::vector<EstimatorEntry>& estimators);

// No two scenarios in one folder (ignoring case), and what compare keeps in memory within
// limits::kMaxCompareTraceBytes, per scenario (at its duration_s or samples key) and in all
// (at `sweep_location`, "FILE:LINE: KEY: ").
void check_scenarios(const CompareConfig& config, const std::string& sweep_location);

// Samples of a scenario compare may keep with `estimators` estimators, and the bytes each
// takes (time, reference, one Estimate per estimator).
double max_compare_samples(std::size_t estimators);
double compare_bytes_per_sample(std::size_t estimators);

}  // namespace edgestamp
