// The `estimators` list of a configuration: each entry an estimator as the user names it,
// with the place it was written, for messages.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/estimator_spec.hpp"

namespace edgestamp {

struct EstimatorConfig {
  EstimatorSpec spec;    // what the plugin is given (calibration_file is the host's, not in it)
  std::string location;  // "FILE:LINE: " of its entry, for messages
  // Where the host keeps this estimator's learned state (an edge calibration table): loaded
  // before the first update, saved when the axis ends. May contain {axis} and {estimator}.
  // Empty: nothing is kept.
  std::string calibration_file;
  std::string calibration_location;  // "FILE:LINE: KEY PATH: " of calibration_file
};

// calibration_file with {axis} and {estimator} replaced; empty when there is none.
std::string calibration_path(const EstimatorConfig& estimator, const std::string& axis);

// The calibration files claimed so far (normalised path -> who writes it), so that no two
// estimators or axes write one file: the second claim is a ConfigError naming both.
class CalibrationFiles {
 public:
  // Claims `path` (calibration_path of `estimator` for `axis`; nothing when empty).
  void claim(const EstimatorConfig& estimator, const std::string& axis, const std::string& path);

 private:
  std::vector<std::pair<std::string, std::string>> claimed_;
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
