// The `compare` configuration: estimators, a base card, scenarios overriding it, a sweep
// (cartesian product over card and estimator parameters) and a tune (estimator parameters
// searched per scenario, the best value kept for the ranking).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/estimator_config.hpp"

namespace edgestamp {

// (key, value) pairs that distinguish a scenario or an estimator variant: parameters.csv.
using ParameterList = std::vector<std::pair<std::string, std::string>>;

// An estimator of the comparison: as configured, or a variant a sweep or tune made of it.
struct EstimatorEntry : EstimatorConfig {
  ParameterList parameters;
  // The name it is ranked under: spec.name, or for a variant of a `tune` grid the name
  // without the tuned keys (all variants of one group compete; the best one is ranked).
  std::string group;
  ParameterList tuned;  // the values this variant takes from `tune`; empty: not tuned
  // Keys set by a sweep or tune axis -> "FILE:LINE: sweep.estimators.NAME.KEY: ", so that a
  // value the plugin refuses is reported where it was written.
  ParameterList key_locations;
};

struct ScenarioEntry {
  std::string name;
  ConfigNode card;  // the base card with this scenario's overrides merged in
  ParameterList parameters;
};

enum class Reference { kExact, kPaper };

// Which per-sample traces are written: every estimator, or only the ranked ones (untuned
// estimators and each tuned one's chosen variant), which keeps a large tune grid small.
enum class Traces { kAll, kRanked };

struct CompareConfig {
  std::string file;
  std::string plugin;           // empty: the default plugin next to the binary
  std::string plugin_location;  // "FILE:LINE: plugin: " when the config names the plugin
  Reference reference = Reference::kExact;
  double warmup_s = 1.0;
  std::string baseline;  // estimator (or tuned group) the improvement is relative to
  Traces traces = Traces::kAll;
  bool tuned = false;  // a `tune` map was given
  std::vector<ScenarioEntry> scenarios;
  std::vector<EstimatorEntry> estimators;
};

CompareConfig load_compare_config(const ConfigNode& root);

// The `estimators` list (read_estimator_configs), each with its parameters.csv columns.
std::vector<EstimatorEntry> read_estimators(const ConfigNode& list);

// The ranking groups in config order: each estimator's group, once.
std::vector<std::string> estimator_groups(const CompareConfig& config);

}  // namespace edgestamp
