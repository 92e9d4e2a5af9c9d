// The `estimators` list of a configuration: each entry an estimator as the user names it,
// with the place it was written, for messages.
#pragma once

#include <string>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/estimator_spec.hpp"

namespace edgestamp {

struct EstimatorConfig {
  EstimatorSpec spec;
  std::string location;  // "FILE:LINE: " of its entry, for messages
};

// {name, type, <strategy parameters>} each; duplicate names refused. Names become file and
// label names, so they may only use letters, digits and . _ - + =.
std::vector<EstimatorConfig> read_estimator_configs(const ConfigNode& list);

// Keys of an estimator entry that are the host's, not the strategy's.
bool is_estimator_meta_key(const std::string& key);

// `text` with every character that is not a letter, digit or one of . _ - = + , [ ] replaced
// by '_': names of estimators and scenarios become file names.
std::string file_safe(std::string text);

}  // namespace edgestamp
