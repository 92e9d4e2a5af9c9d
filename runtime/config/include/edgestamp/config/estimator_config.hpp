// The `estimators` list of a configuration: each entry an estimator as the user names it,
// with the place it was written, for messages.
#pragma once

#include <cstddef>
#include <memory>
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
  // `plugin: PATH`: the estimator's own plugin, opened (once per file, shared) when the
  // config is read; a relative PATH is relative to the config file's folder. Null: the
  // command's plugin (--plugin, else the config's top-level `plugin:`, else the default).
  std::shared_ptr<const PluginLibrary> plugin;
  std::string plugin_location;  // "FILE:LINE: KEY PATH: " of `plugin`, when it is given
};

// The plugin that creates `estimator`: its own, else `fallback` (the command's).
const PluginLibrary& plugin_of(const EstimatorConfig& estimator, const PluginLibrary& fallback);

// The plugins `estimators` use, each once in order of first use, as one line each:
// "PATH (NAME VERSION): estimator, estimator". Names a plugin gives are escaped.
std::vector<std::string> plugin_lines(const std::vector<const EstimatorConfig*>& estimators,
                                      const PluginLibrary& fallback);
// The same from (name, its plugin) pairs.
std::vector<std::string> plugin_lines(
    const std::vector<std::pair<std::string, const PluginLibrary*>>& estimators);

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

// {name, type, [plugin], [calibration_file], <strategy parameters>} each. Names become file and
// label names: each must be a safe file name (file_name_problem), and no two may differ only in
// case.
std::vector<EstimatorConfig> read_estimator_configs(const ConfigNode& list);

// Keys of an estimator entry that are the host's, not the strategy's.
bool is_estimator_meta_key(const std::string& key);

// `text` with every character that is not a letter, digit or one of . _ - = + , [ ] replaced
// by '_': names of estimators and scenarios become file names.
std::string file_safe(std::string text);

// Why `name` cannot be a file or folder name of its own (a trace, a scenario's folder, a
// calibration file through {axis} or {estimator}), or empty when it can: it must not be empty,
// "." or "..", longer than `max_length` bytes, or use a character file_safe would replace
// (so no '/', NUL, newline or other control character). The name is shown escaped.
std::string file_name_problem(const std::string& name, std::size_t max_length);

// `text` in lower case (ASCII): names that differ only in case are one file on a
// case-insensitive file system (a USB stick, macOS, Windows shares).
std::string folded(std::string text);

}  // namespace edgestamp
