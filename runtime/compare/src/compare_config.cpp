#include "edgestamp/compare/compare_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "compare_limits.hpp"
#include "edgestamp/config/limits.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? end : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

struct SweepAxis {
  std::vector<std::string> path;  // after "card." or "estimators.NAME."
  std::vector<ConfigNode> values;
  std::string location;  // "FILE:LINE: sweep.estimators.NAME.KEY: "
  bool tuned = false;    // from `tune`: its values compete instead of being separate estimators
};

// Every combination of one value per axis (the cartesian product), in order.
std::vector<std::vector<std::size_t>> combinations(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::size_t>> out(1);
  for (const SweepAxis& axis : axes) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& prefix : out) {
      for (std::size_t i = 0; i < axis.values.size(); ++i) {
        next.push_back(prefix);
        next.back().push_back(i);
      }
    }
    out = std::move(next);
  }
  return out;
}

// The number of combinations() of `axes`, counted before the product is built (a sweep of
// 10^6 points took gigabytes before anything ran); saturates instead of overflowing.
std::uint64_t points(const std::vector<SweepAxis>& axes) {
  std::uint64_t n = 1;
  for (const SweepAxis& axis : axes) {
    const std::uint64_t values = axis.values.size();
    n = values != 0 && n > UINT64_MAX / values ? UINT64_MAX : n * values;
  }
  return n;
}

using EstimatorAxes = std::map<std::string, std::vector<SweepAxis>>;

// The `sweep` or `tune` map. Both give estimator axes; only a sweep may vary the card (a
// tuned card key would pick the easiest scenario, not the best estimator).
void read_axes(const ConfigNode& map, const std::set<std::string>& names, bool tune,
               std::vector<SweepAxis>& card_axes, EstimatorAxes& estimator_axes) {
  for (const std::string& key : map.keys()) {
    const ConfigNode values = map.child(key);
    SweepAxis axis{
        {}, values.elements(), location(values.file(), values.line()) + values.path() + ": ", tune};
    const char* what = tune ? "a tune" : "a sweep";
    if (axis.values.empty()) values.fail(std::string(what) + " needs at least one value");
    const auto parts = split(key, '.');
    if (!tune && parts.size() >= 2 && parts[0] == "card") {
      axis.path.assign(parts.begin() + 1, parts.end());
      card_axes.push_back(std::move(axis));
    } else if (parts.size() == 3 && parts[0] == "estimators") {
      if (names.count(parts[1]) == 0) values.fail("no estimator named '" + parts[1] + "'");
      if (is_estimator_meta_key(parts[2])) {
        values.fail("'" + parts[2] + "' names the estimator; only its parameters vary");
      }
      if (tune) {
        std::set<std::string> seen;
        for (const ConfigNode& value : axis.values) {
          if (!seen.insert(value.scalar()).second) {
            value.fail("'" + value.scalar() + "' is listed twice");
          }
        }
      }
      for (const SweepAxis& other : estimator_axes[parts[1]]) {
        if (other.path[0] == parts[2]) {
          values.fail("is also in sweep: an estimator key is swept or tuned, not both");
        }
      }
      axis.path = {parts[2]};
      estimator_axes[parts[1]].push_back(std::move(axis));
    } else if (tune) {
      values.fail("tune keys are estimators.<name>.<key> (vary the card with sweep)");
    } else {
      values.fail("sweep keys are card.<key>[.<key>...] or estimators.<name>.<key>");
    }
  }
  map.reject_unknown();
}

// Each estimator over its own axes, the cartesian product: ts -> ts[skip=0], ts[skip=1], ...
// Swept keys make separate estimators (the group keeps their values in its name); tuned keys
// make variants of one group that the ranking lets compete.
std::vector<EstimatorEntry> expand_estimators(const std::vector<EstimatorEntry>& bases,
                                              const EstimatorAxes& estimator_axes) {
  std::vector<EstimatorEntry> out;
  for (const EstimatorEntry& base : bases) {
    const auto axes = estimator_axes.find(base.spec.name);
    if (axes == estimator_axes.end()) {
      out.push_back(base);
      continue;
    }
    for (const auto& combination : combinations(axes->second)) {
      EstimatorEntry variant = base;
      std::string suffix;
      std::string swept;
      for (std::size_t a = 0; a < combination.size(); ++a) {
        const SweepAxis& axis = axes->second[a];
        const std::string& key = axis.path[0];
        const std::string value = axis.values[combination[a]].scalar();
        std::erase_if(variant.spec.parameters, [&](const Parameter& p) { return p.key == key; });
        variant.spec.parameters.push_back({key, value});
        std::erase_if(variant.parameters, [&](const auto& p) { return p.first == key; });
        variant.parameters.emplace_back(key, value);
        variant.key_locations.emplace_back(key, axis.location);
        if (axis.tuned) variant.tuned.emplace_back(key, value);
        const std::string pair = key + "=" + value;
        suffix += (suffix.empty() ? "" : ",") + pair;
        if (!axis.tuned) swept += (swept.empty() ? "" : ",") + pair;
      }
      variant.spec.name = file_safe(base.spec.name + "[" + suffix + "]");
      variant.group =
          swept.empty() ? base.spec.name : file_safe(base.spec.name + "[" + swept + "]");
      out.push_back(std::move(variant));
    }
  }
  return out;
}

// parameters.csv holds numbers where the config wrote an expression ("pi/2").
std::string value_text(const std::string& scalar) {
  const auto value = parse_config_number(scalar);
  if (!value) return scalar;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", *value);
  return buffer;
}

void flatten(const YAML::Node& node, ParameterList& out) {
  if (!node.IsMap()) return;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) continue;  // refused by the card's reject_unknown()
    if (entry.second.IsMap()) {
      flatten(entry.second, out);
    } else if (entry.second.IsScalar()) {
      out.emplace_back(entry.first.Scalar(), value_text(entry.second.Scalar()));
    }
  }
}

}  // namespace

std::vector<std::string> estimator_groups(const CompareConfig& config) {
  std::vector<std::string> groups;
  for (const EstimatorEntry& e : config.estimators) {
    if (std::find(groups.begin(), groups.end(), e.group) == groups.end()) {
      groups.push_back(e.group);
    }
  }
  return groups;
}

std::vector<EstimatorEntry> read_estimators(const ConfigNode& list) {
  std::vector<EstimatorEntry> estimators;
  std::vector<EstimatorConfig> configs = read_estimator_configs(list);
  const std::vector<ConfigNode> entries = list.elements();
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const std::string problem =
        estimator_name_problem(configs[i].spec.name, limits::kMaxNameLength);
    if (!problem.empty()) entries[i].fail_at("name", problem);
  }
  for (EstimatorConfig& base : configs) {
    EstimatorEntry& e = estimators.emplace_back();
    static_cast<EstimatorConfig&>(e) = std::move(base);
    e.group = e.spec.name;
    e.parameters.emplace_back("strategy", e.spec.strategy);
    for (const Parameter& p : e.spec.parameters) e.parameters.emplace_back(p.key, p.value);
    // The host's key, not the plugin's, but as configured it belongs in parameters.csv.
    if (!e.calibration_file.empty())
      e.parameters.emplace_back("calibration_file", e.calibration_file);
  }
  return estimators;
}

CompareConfig load_compare_config(const ConfigNode& root) {
  if (!root.is_map()) root.fail("the configuration must be a map of keys");
  CompareConfig config;
  config.file = root.file();
  config.plugin = root.path_value("plugin", "");
  if (root.has("plugin")) {
    config.plugin_location = location(root.file(), root.child("plugin").line()) + "plugin: ";
  }
  config.reference = root.choice("reference", "exact", {"exact", "paper"}) == "paper"
                         ? Reference::kPaper
                         : Reference::kExact;
  config.warmup_s = root.number("warmup_s", 1.0);
  if (config.warmup_s < 0.0) root.fail_at("warmup_s", "must be >= 0");
  config.baseline = root.text("baseline", "");
  config.traces =
      root.choice("traces", "all", {"all", "ranked"}) == "ranked" ? Traces::kRanked : Traces::kAll;

  const std::vector<EstimatorEntry> base_estimators = read_estimators(root.child("estimators"));
  if (base_estimators.empty()) root.fail_at("estimators", "list at least one estimator");
  std::set<std::string> names;
  for (const EstimatorEntry& e : base_estimators) names.insert(e.spec.name);

  const ConfigNode card = root.child("card");
  if (!card.is_map()) card.fail("expected a map of keys");

  // Sweep axes: "card.a.b" varies the scenarios, "estimators.NAME.key" an estimator; tune
  // axes vary estimators only.
  std::vector<SweepAxis> card_axes;
  EstimatorAxes estimator_axes;
  if (const auto sweep = root.optional_child("sweep")) {
    read_axes(*sweep, names, false, card_axes, estimator_axes);
  }
  if (const auto tune = root.optional_child("tune")) {
    read_axes(*tune, names, true, card_axes, estimator_axes);
    config.tuned = true;
  }
  std::uint64_t estimator_count = 0;
  for (const EstimatorEntry& e : base_estimators) {
    const auto axes = estimator_axes.find(e.spec.name);
    const std::uint64_t n = axes == estimator_axes.end() ? 1 : points(axes->second);
    estimator_count = n > UINT64_MAX - estimator_count ? UINT64_MAX : estimator_count + n;
  }
  if (estimator_count > limits::kMaxEstimators) {
    const std::string where = estimator_axes.empty() ? location(root.file(), root.line())
                                                     : estimator_axes.begin()->second[0].location;
    throw ConfigError(where + "the estimators with their sweep and tune variants are " +
                      count_text(estimator_count) + " estimators: at most " +
                      std::to_string(limits::kMaxEstimators) + "; sweep fewer values");
  }
  config.estimators = expand_estimators(base_estimators, estimator_axes);
  check_estimator_names(config.estimators);

  // Scenarios: the listed ones (or one from the card alone), each over the card sweep.
  std::vector<ScenarioEntry> bases;
  if (const auto scenarios = root.optional_child("scenarios")) {
    std::map<std::string, std::string> scenario_names;  // folded -> as written
    const std::vector<ConfigNode> entries = scenarios->elements();
    if (entries.size() > limits::kMaxScenarios) {
      scenarios->fail(std::to_string(entries.size()) + " scenarios: at most " +
                      std::to_string(limits::kMaxScenarios));
    }
    for (const ConfigNode& entry : entries) {
      ScenarioEntry s{entry.text("name"), card, {}};
      const auto [it, added] = scenario_names.emplace(folded(s.name), s.name);
      if (!added && it->second == s.name) {
        entry.fail_at("name", "scenario " + in_quotes(s.name) + " is defined twice");
      }
      if (!added) {
        entry.fail_at("name", "scenario " + in_quotes(s.name) + " and scenario " +
                                  in_quotes(it->second) +
                                  " differ only in case: on a case-insensitive file system "
                                  "their folders would be one");
      }
      if (const std::string problem = scenario_name_problem(s.name, limits::kMaxNameLength);
          !problem.empty()) {
        entry.fail_at("name", problem);
      }
      if (const auto overrides = entry.optional_child("card")) {
        s.card = card.derived(merged_yaml(card.yaml(), overrides->yaml()), "card");
        flatten(overrides->yaml(), s.parameters);
      }
      entry.reject_unknown();
      bases.push_back(std::move(s));
    }
  } else {
    bases.push_back({card_axes.empty() ? "default" : "", card, {}});
  }
  if (bases.empty()) root.fail_at("scenarios", "list at least one scenario");
  // Where a message about all scenarios together points: the sweep that multiplies them,
  // else the list.
  const std::string scenarios_location =
      !card_axes.empty() ? card_axes.front().location
      : root.has("scenarios")
          ? location(root.file(), root.child("scenarios").line()) + "scenarios: "
          : location(root.file(), root.line());
  if (const std::uint64_t n = points(card_axes); n > limits::kMaxScenarios / bases.size()) {
    const std::string what =
        std::to_string(bases.size()) + " scenarios " +
        (card_axes.empty() ? std::string() : "over " + count_text(n) + " card sweep points ") +
        "make more than " + std::to_string(limits::kMaxScenarios) +
        " scenarios, the most compare runs: sweep fewer values";
    throw ConfigError(scenarios_location + what);
  }
  for (const ScenarioEntry& base : bases) {
    for (const auto& combination : combinations(card_axes)) {
      ScenarioEntry s = base;
      YAML::Node node = base.card.yaml();
      std::string suffix;
      for (std::size_t a = 0; a < combination.size(); ++a) {
        const SweepAxis& axis = card_axes[a];
        const ConfigNode& value = axis.values[combination[a]];
        // Node::operator= writes through to the node it refers to; reset() only rebinds.
        node.reset(with_yaml_value(node, axis.path, value.yaml()));
        std::erase_if(s.parameters, [&](const auto& p) { return p.first == axis.path.back(); });
        s.parameters.emplace_back(axis.path.back(), value_text(value.scalar()));
        suffix += (suffix.empty() ? "" : ",") + axis.path.back() + "=" + value.scalar();
      }
      if (!combination.empty()) {
        s.card = base.card.derived(node, "card");
        s.name = file_safe(base.name.empty() ? suffix : base.name + "," + suffix);
        // A name a sweep makes: its values are file_safe, but its length is not bounded.
        if (const std::string problem =
                scenario_name_problem(s.name, limits::kMaxGeneratedNameLength);
            !problem.empty()) {
          throw ConfigError(card_axes.front().location + "scenario " + problem);
        }
      }
      config.scenarios.push_back(std::move(s));
    }
  }
  check_scenarios(config, scenarios_location);

  // Each scenario is its own encoder: in `compare`, {axis} in calibration_file is the
  // scenario's name, and no two scenarios or estimators may write one table.
  CalibrationFiles files;
  for (const ScenarioEntry& s : config.scenarios) {
    for (const EstimatorEntry& e : config.estimators) {
      files.claim(e, "scenario '" + s.name + "'", calibration_path(e, s.name));
    }
  }

  if (config.baseline.empty()) config.baseline = config.estimators.front().group;
  bool baseline_found = false;
  for (const EstimatorEntry& e : config.estimators) {
    baseline_found |= e.spec.name == config.baseline || e.group == config.baseline;
  }
  if (!baseline_found) root.fail_at("baseline", "no estimator named '" + config.baseline + "'");
  // Keys of the DDS runtime, which shares this file.
  root.mark_used("dds");
  root.mark_used("axes");
  root.reject_unknown();
  return config;
}

}  // namespace edgestamp
