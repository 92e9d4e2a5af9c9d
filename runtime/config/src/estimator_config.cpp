#include "edgestamp/config/estimator_config.hpp"

#include <set>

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
  entry.reject_unknown();
  return e;
}

}  // namespace

bool is_estimator_meta_key(const std::string& key) { return key == "name" || key == "type"; }

std::string file_safe(std::string text) {
  for (char& c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '=' || c == '+' || c == ',' ||
                    c == '[' || c == ']';
    if (!ok) c = '_';
  }
  return text;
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
