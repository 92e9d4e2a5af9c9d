#include "edgestamp/config/estimator_config.hpp"

#include <filesystem>
#include <set>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

EstimatorConfig read_entry(const ConfigNode& entry) {
  if (!entry.is_map()) entry.fail("an estimator is a map with at least 'name' and 'type'");
  EstimatorConfig e;
  e.spec.name = entry.text("name");
  e.spec.strategy = entry.text("type");
  e.location = location(entry.file(), entry.line());
  if (file_safe(e.spec.name) != e.spec.name) {
    entry.fail_at("name", "'" + e.spec.name + "' may only use letters, digits and . _ - + =");
  }
  for (const std::string& key : entry.keys()) {
    if (is_estimator_meta_key(key)) continue;
    e.spec.parameters.push_back({key, entry.text(key)});
  }
  if (entry.has("calibration_file")) {
    e.calibration_file = entry.text("calibration_file");
    const ConfigNode value = entry.child("calibration_file");
    e.calibration_location = location(entry.file(), value.line()) + value.path() + ": ";
    if (e.calibration_file.empty()) entry.fail_at("calibration_file", "must not be empty");
  }
  entry.reject_unknown();
  return e;
}

}  // namespace

bool is_estimator_meta_key(const std::string& key) {
  return key == "name" || key == "type" || key == "calibration_file";
}

std::string file_safe(std::string text) {
  for (char& c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '=' || c == '+' || c == ',' ||
                    c == '[' || c == ']';
    if (!ok) c = '_';
  }
  return text;
}

std::string calibration_path(const EstimatorConfig& estimator, const std::string& axis) {
  std::string path = estimator.calibration_file;
  for (const auto& [field, value] : {std::pair<std::string, std::string>{"{axis}", axis},
                                     {"{estimator}", estimator.spec.name}}) {
    for (auto at = path.find(field); at != std::string::npos; at = path.find(field, at)) {
      path.replace(at, field.size(), value);
      at += value.size();
    }
  }
  return path;
}

void CalibrationFiles::claim(const EstimatorConfig& estimator, const std::string& axis,
                             const std::string& path) {
  if (path.empty()) return;
  std::error_code ignored;
  const std::string key =
      std::filesystem::weakly_canonical(std::filesystem::absolute(path, ignored), ignored)
          .lexically_normal();
  const std::string who = "estimator '" + estimator.spec.name + "' of " + axis;
  for (const auto& [claimed, owner] : claimed_) {
    if (claimed == key) {
      throw ConfigError(estimator.calibration_location + "'" + path + "' for " + who +
                        " is also written by " + owner +
                        ": each estimator and axis needs its own file (use {axis})");
    }
  }
  // "FILE:LINE: estimators.ts.calibration_file: " -> "FILE:LINE"
  const std::string& where = estimator.calibration_location;
  claimed_.emplace_back(key, who + " (" + where.substr(0, where.find(": ")) + ")");
}

std::vector<EstimatorConfig> read_estimator_configs(const ConfigNode& list) {
  std::vector<EstimatorConfig> estimators;
  std::set<std::string> names;
  for (const ConfigNode& entry : list.elements()) {
    estimators.push_back(read_entry(entry));
    if (!names.insert(estimators.back().spec.name).second) {
      entry.fail_at("name", "estimator '" + estimators.back().spec.name + "' is defined twice");
    }
  }
  return estimators;
}

}  // namespace edgestamp
