// The names of the files `compare` writes itself, in --out and in each scenario's folder.
// The writers use these constants, and the configuration refuses a scenario or estimator
// whose file or folder would take one of them (compare_config.cpp), so that no name a user
// gives can replace a file of the tool.
#pragma once

#include <array>
#include <string_view>

namespace edgestamp::output {

inline constexpr std::string_view kSummary = "summary.csv";
inline constexpr std::string_view kParameters = "parameters.csv";
inline constexpr std::string_view kRanking = "ranking.csv";
inline constexpr std::string_view kOverallRanking = "overall_ranking.csv";
inline constexpr std::string_view kTuning = "tuning.csv";
// The folder the CLI has the plotter write into (runtime/cli/compare_command.cpp).
inline constexpr std::string_view kPlots = "plots";

// In a scenario's folder, besides <estimator>.csv.
inline constexpr std::string_view kReference = "reference.csv";
inline constexpr std::string_view kEdgeErrors = "edge_errors.csv";

inline constexpr std::string_view kTraceExtension = ".csv";

// Entries of --out that are not scenario folders.
inline constexpr std::array<std::string_view, 6> kTopLevel = {
    kSummary, kParameters, kRanking, kOverallRanking, kTuning, kPlots};
// Files of a scenario's folder that are not an estimator's trace.
inline constexpr std::array<std::string_view, 2> kScenarioFiles = {kReference, kEdgeErrors};

}  // namespace edgestamp::output
