// `tune`: every value of an estimator's grid runs on every scenario (they are ordinary
// estimators of the config, expanded like a sweep); per scenario the ranking keeps the variant
// with the lowest RMS velocity error. tuning.csv lists the grid and what was chosen.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"

namespace edgestamp {

inline constexpr std::size_t kNoVariant = static_cast<std::size_t>(-1);

// A run has errors to rank by: a reference, samples past the warm-up, finite RMS values.
bool rankable(const ScenarioRun& run, const EstimatorRun& estimator);

struct GroupChoice {
  std::string group;
  std::vector<std::size_t> variants;  // indices into config.estimators / run.estimators
  std::size_t chosen = kNoVariant;    // kNoVariant: no variant is rankable in this scenario
};

// One entry per group of estimator_groups(config), in that order. The chosen variant has the
// lowest RMS velocity error; ties go to the lower RMS acceleration error, then to the earlier
// grid point, so the choice does not depend on anything but the numbers and the config.
std::vector<GroupChoice> choose_variants(const CompareConfig& config, const ScenarioRun& run);

// The variant `name` stands for in `run`: the estimator of that name, or a group's chosen
// variant. kNoVariant when neither exists.
std::size_t resolve_estimator(const CompareConfig& config, const ScenarioRun& run,
                              const std::string& name);

// Whether the chosen variant sits at the first or last value of one of its tuned keys, for a
// key with at least three values: the best value may then lie outside the grid.
bool at_grid_end(const CompareConfig& config, const GroupChoice& choice);

// "key=value,key=value" of a variant's tuned values; "" when not tuned.
std::string tuned_text(const EstimatorEntry& entry);

// tuning.csv: scenario,estimator,variant,key,value,rms_velocity,rms_acceleration,chosen with
// one row per tuned variant and tuned key (a grid over two keys has two rows per variant).
void write_tuning(const std::filesystem::path& path, const CompareConfig& config,
                  const std::vector<ScenarioRun>& runs);

}  // namespace edgestamp
