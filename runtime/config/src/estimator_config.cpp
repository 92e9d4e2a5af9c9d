#include "edgestamp/config/estimator_config.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "edgestamp/config/limits.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

// `plugin: PATH` of an entry: opened now, so that a missing file, a library that is not a
// plugin, one of another ABI or one without the entry's strategy is the config's error,
// named at its key, before anything runs.
void read_plugin(const ConfigNode& entry, EstimatorConfig& e) {
  const std::string written = entry.path_value("plugin");
  const ConfigNode value = entry.child("plugin");
  e.plugin_location = location(entry.file(), value.line()) + value.path() + ": ";
  if (written.empty()) {
    entry.fail_at("plugin", "must not be empty (leave the key out for the command's plugin)");
  }
  // Relative to the config (path_value), and absolute in every message.
  std::filesystem::path path = written;
  std::error_code ignored;
  path = std::filesystem::absolute(path, ignored).lexically_normal();
  try {
    e.plugin = PluginLibrary::open_shared(path.string());
  } catch (const Error& error) {
    throw ConfigError(e.plugin_location + error.what());
  }
  if (!e.plugin->has_strategy(e.spec.strategy)) {
    std::string offers;
    for (const std::string& name : e.plugin->strategy_names()) {
      offers += (offers.empty() ? "" : ", ") + escaped(name, 64);
    }
    entry.fail_at("plugin", in_quotes(path.string()) + " has no strategy " +
                                in_quotes(e.spec.strategy) + " (the type of estimator " +
                                in_quotes(e.spec.name) +
                                "; it offers: " + (offers.empty() ? "none" : offers) + ")");
  }
}

EstimatorConfig read_entry(const ConfigNode& entry) {
  if (!entry.is_map()) entry.fail("an estimator is a map with at least 'name' and 'type'");
  EstimatorConfig e;
  e.spec.name = entry.text("name");
  e.spec.strategy = entry.text("type");
  e.location = location(entry.file(), entry.line());
  if (const std::string problem = file_name_problem(e.spec.name, limits::kMaxNameLength);
      !problem.empty()) {
    entry.fail_at("name", problem);
  }
  for (const std::string& key : entry.keys()) {
    if (is_estimator_meta_key(key)) continue;
    e.spec.parameters.push_back({key, entry.text(key)});
  }
  if (entry.has("calibration_file")) {
    e.calibration_file = entry.path_value("calibration_file");
    const ConfigNode value = entry.child("calibration_file");
    e.calibration_location = location(entry.file(), value.line()) + value.path() + ": ";
    if (e.calibration_file.empty()) entry.fail_at("calibration_file", "must not be empty");
  }
  if (entry.has("plugin")) read_plugin(entry, e);
  entry.reject_unknown();
  return e;
}

}  // namespace

bool is_estimator_meta_key(const std::string& key) {
  return key == "name" || key == "type" || key == "calibration_file" || key == "plugin";
}

const PluginLibrary& plugin_of(const EstimatorConfig& estimator, const PluginLibrary& fallback) {
  return estimator.plugin ? *estimator.plugin : fallback;
}

std::vector<std::string> plugin_lines(const std::vector<const EstimatorConfig*>& estimators,
                                      const PluginLibrary& fallback) {
  std::vector<std::pair<std::string, const PluginLibrary*>> pairs;
  for (const EstimatorConfig* e : estimators)
    pairs.emplace_back(e->spec.name, &plugin_of(*e, fallback));
  return plugin_lines(pairs);
}

std::vector<std::string> plugin_lines(
    const std::vector<std::pair<std::string, const PluginLibrary*>>& estimators) {
  std::vector<std::pair<const PluginLibrary*, std::vector<std::string>>> uses;
  for (const auto& [name, from] : estimators) {
    // A copy: clang 14 cannot capture a structured binding in a lambda.
    const PluginLibrary* library = from;
    if (library == nullptr) continue;
    auto use =
        std::find_if(uses.begin(), uses.end(), [&](const auto& u) { return u.first == library; });
    if (use == uses.end()) use = uses.insert(uses.end(), {library, {}});
    // An axis's list repeats the top-level names, a tune grid one group: each name once.
    if (std::find(use->second.begin(), use->second.end(), name) == use->second.end()) {
      use->second.push_back(name);
    }
  }
  std::vector<std::string> lines;
  for (const auto& [library, names] : uses) {
    const edgestamp_plugin_descriptor& d = library->descriptor();
    std::string line = escaped(library->path(), 512) + " (" + escaped(d.plugin_name, 64) + " " +
                       escaped(d.plugin_version, 64) + "):";
    for (std::size_t i = 0; i < names.size(); ++i) line += (i == 0 ? " " : ", ") + names[i];
    lines.push_back(std::move(line));
  }
  return lines;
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

std::string folded(std::string text) {
  for (char& c : text) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return text;
}

std::string file_name_problem(const std::string& name, std::size_t max_length) {
  if (name.empty()) return "must not be empty: it becomes a file name";
  if (name == "." || name == "..") {
    return in_quotes(name) +
           " is not a file name (it is a folder: the output would land outside "
           "its own)";
  }
  if (name.size() > max_length) {
    return in_quotes(name) + " is " + std::to_string(name.size()) +
           " characters long: a name becomes a file name, at most " + std::to_string(max_length);
  }
  if (file_safe(name) != name) {
    return in_quotes(name) + " may only use letters, digits and . _ - + = , [ ]";
  }
  return {};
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
      throw ConfigError(estimator.calibration_location + in_quotes(path) + " for " + who +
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
  std::map<std::string, std::string> names;  // folded -> as written
  const std::vector<ConfigNode> entries = list.elements();
  if (entries.size() > limits::kMaxEstimators) {
    list.fail(std::to_string(entries.size()) + " estimators: at most " +
              std::to_string(limits::kMaxEstimators));
  }
  for (const ConfigNode& entry : entries) {
    estimators.push_back(read_entry(entry));
    const std::string& name = estimators.back().spec.name;
    const auto [it, added] = names.emplace(folded(name), name);
    if (!added && it->second == name) {
      entry.fail_at("name", "estimator " + in_quotes(name) + " is defined twice");
    }
    if (!added) {
      entry.fail_at("name", "estimator " + in_quotes(name) + " and estimator " +
                                in_quotes(it->second) +
                                " differ only in case: on a case-insensitive file system their "
                                "files would be one");
    }
  }
  return estimators;
}

}  // namespace edgestamp
