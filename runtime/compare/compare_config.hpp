// The `compare` configuration: estimators, a base card, scenarios overriding it, and a
// sweep (cartesian product over card and estimator parameters).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "edgestamp/runtime/config_node.hpp"
#include "edgestamp/runtime/estimator_spec.hpp"

namespace edgestamp {

// (key, value) pairs that distinguish a scenario or an estimator variant: parameters.csv.
using ParameterList = std::vector<std::pair<std::string, std::string>>;

struct EstimatorEntry {
  EstimatorSpec spec;
  std::string location;  // "FILE:LINE: " of its entry, for messages
  ParameterList parameters;
};

struct ScenarioEntry {
  std::string name;
  ConfigNode card;  // the base card with this scenario's overrides merged in
  ParameterList parameters;
};

enum class Reference { kExact, kPaper };

struct CompareConfig {
  std::string file;
  std::string plugin;           // empty: the default plugin next to the binary
  std::string plugin_location;  // "FILE:LINE: plugin: " when the config names the plugin
  Reference reference = Reference::kExact;
  double warmup_s = 1.0;
  std::string baseline;  // estimator the improvement is relative to; default: the first
  std::vector<ScenarioEntry> scenarios;
  std::vector<EstimatorEntry> estimators;
};

CompareConfig load_compare_config(const ConfigNode& root);

// The `estimators` list: {name, type, <strategy parameters>} each; duplicate names refused.
std::vector<EstimatorEntry> read_estimators(const ConfigNode& list);

// Keys of an estimator entry that are the host's, not the strategy's.
bool is_estimator_meta_key(const std::string& key);

}  // namespace edgestamp
