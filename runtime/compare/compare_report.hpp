// What `compare` shows and writes: an aligned table, summary.csv, parameters.csv and one
// trace CSV per scenario and estimator. Same input, same bytes.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "compare_config.hpp"
#include "compare_runner.hpp"

namespace edgestamp {

void print_table(std::FILE* out, const CompareConfig& config, const std::vector<ScenarioRun>& runs);

// Creates `dir` and writes summary.csv, parameters.csv, <scenario>/<estimator>.csv and
// <scenario>/reference.csv. Throws Error naming the file it could not write.
void write_results(const std::string& dir, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs);

}  // namespace edgestamp
