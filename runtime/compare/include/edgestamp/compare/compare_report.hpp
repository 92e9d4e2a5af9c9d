// What `compare` shows and writes: an aligned table and the ranking; summary.csv,
// parameters.csv, ranking.csv, overall_ranking.csv, tuning.csv (with `tune`), and per
// scenario a trace CSV per estimator, the reference and the true edge errors. Same input,
// same bytes.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"

namespace edgestamp {

void print_table(std::FILE* out, const CompareConfig& config, const std::vector<ScenarioRun>& runs);

// "Estimators by plugin": each plugin the run used, its file, name and version, and the
// estimators (tuned groups once) it made.
void print_plugins(std::FILE* out, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs);

// What the CLI prints: the table (unless the config tunes: then summary.csv holds it), the
// plugins, then the ranking per scenario and overall.
void print_report(std::FILE* out, const CompareConfig& config,
                  const std::vector<ScenarioRun>& runs);

// Creates `dir` and writes summary.csv, parameters.csv, ranking.csv, overall_ranking.csv,
// tuning.csv (only with `tune`), <scenario>/<estimator>.csv (every estimator, or with
// `traces: ranked` only the ranked ones), <scenario>/reference.csv and, for a simulated card,
// <scenario>/edge_errors.csv. Throws Error naming the file it could not write.
void write_results(const std::string& dir, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs);

}  // namespace edgestamp
