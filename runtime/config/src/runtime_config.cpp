#include "edgestamp/config/runtime_config.hpp"

#include <set>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/limits.hpp"
#include "edgestamp/core/card_driver.hpp"

namespace edgestamp {

namespace {

// `axes: N`: N copies of the card, each encoder with its own error seed (seed + id), as N
// real encoders each have their own imperfections.
std::vector<AxisEntry> numbered_axes(const ConfigNode& card, std::int64_t count) {
  std::vector<AxisEntry> axes;
  if (card_type(card) == "driver") {
    // Axis i of the node is axis (card.axis + i) of one card: the axes share it.
    const std::int64_t first = card.integer("axis", 0, 0, kMaxDriverAxes - 1);
    for (std::int64_t id = 0; id < count; ++id) {
      const YAML::Node node =
          with_yaml_value(card.yaml(), {"axis"}, YAML::Node(std::to_string(first + id)));
      axes.push_back({static_cast<std::uint32_t>(id), card.derived(node, "card"), {}});
    }
    return axes;
  }
  std::uint64_t base_seed = 1;
  if (card.has("errors") && card.child("errors").has("seed")) {
    base_seed = card.child("errors").unsigned_integer("seed", 1);
  }
  for (std::int64_t id = 0; id < count; ++id) {
    YAML::Node seed(std::to_string(base_seed + static_cast<std::uint64_t>(id)));
    const YAML::Node node = with_yaml_value(card.yaml(), {"errors", "seed"}, seed);
    axes.push_back({static_cast<std::uint32_t>(id), card.derived(node, "card"), {}});
  }
  return axes;
}

std::string mib(std::uint64_t bytes) {
  return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

std::string too_many(std::uint64_t count) {
  return std::to_string(count) + " axes: at most " + std::to_string(limits::kMaxAxes) +
         " (an EncoderEventFrame holds " + std::to_string(limits::kMaxAxes) +
         "; give more card nodes instead)";
}

}  // namespace

std::string axis_name(std::uint32_t id) { return "axis " + std::to_string(id); }

std::vector<EstimatorConfig> estimators_of(const RuntimeConfig& config, std::uint32_t id) {
  for (const AxisEntry& axis : config.axes) {
    if (axis.id == id) return axis.estimators;
  }
  std::vector<EstimatorConfig> estimators = config.estimators;
  for (EstimatorConfig& e : estimators)
    e.calibration_file = calibration_path(e, std::to_string(id));
  return estimators;
}

RuntimeConfig load_runtime_config(const ConfigNode& root) {
  if (!root.is_map()) root.fail("the configuration must be a map of keys");
  RuntimeConfig config;
  config.file = root.file();
  config.plugin = root.path_value("plugin", "");
  const ConfigNode card = root.child("card");
  if (!card.is_map()) card.fail("expected a map of keys");
  // A driver's card says its rate itself (describe(): from its parameters, nothing opened).
  config.rate_hz = card_type(card) == "driver" ? card_properties(card).rate_hz
                                               : card.positive_number("rate_hz", 1e3);

  if (const auto axes = root.optional_child("axes")) {
    if (axes->yaml().IsScalar()) {
      // Read with a wide range, so that the message can say where the limit comes from.
      const std::int64_t count = root.integer("axes", 1, 1, 0xFFFFFFFFLL);
      if (static_cast<std::uint64_t>(count) > limits::kMaxAxes) {
        root.fail_at("axes", too_many(static_cast<std::uint64_t>(count)));
      }
      config.axes = numbered_axes(card, count);
    } else {
      std::set<std::uint32_t> ids;
      const std::vector<ConfigNode> entries = axes->elements();
      if (entries.size() > limits::kMaxAxes) axes->fail(too_many(entries.size()));
      for (const ConfigNode& entry : entries) {
        const auto id = static_cast<std::uint32_t>(entry.integer("id", 0, 0, 0xFFFFFFFFLL));
        if (!ids.insert(id).second) entry.fail_at("id", "axis " + std::to_string(id) + " twice");
        ConfigNode axis_card = card;
        if (const auto overrides = entry.optional_child("card")) {
          axis_card = card.derived(merged_yaml(card.yaml(), overrides->yaml()), "card");
        }
        std::vector<EstimatorConfig> own;
        if (const auto list = entry.optional_child("estimators")) {
          own = read_estimator_configs(*list);
          if (own.empty()) list->fail("list at least one estimator, or leave the key out");
        }
        entry.reject_unknown();
        config.axes.push_back({id, axis_card, std::move(own)});
      }
    }
  } else {
    config.axes.push_back({0, card, {}});
  }
  if (config.axes.empty()) root.fail_at("axes", "list at least one axis");

  if (root.has("estimators")) config.estimators = read_estimator_configs(root.child("estimators"));
  root.mark_used("estimators");
  CalibrationFiles files;
  for (AxisEntry& axis : config.axes) {
    if (axis.estimators.empty()) axis.estimators = config.estimators;
    for (EstimatorConfig& e : axis.estimators) {
      e.calibration_file = calibration_path(e, std::to_string(axis.id));
      files.claim(e, axis_name(axis.id), e.calibration_file);
    }
  }
  // A simulated encoder keeps its true edge positions, 32 bytes per line: 10^7 lines on
  // every one of 1024 axes would be 320 GB.
  std::uint64_t edge_bytes = 0;
  for (const AxisEntry& axis : config.axes) edge_bytes += card_size(axis.card).edge_table_bytes;
  if (edge_bytes > limits::kMaxEdgeTableBytes) {
    const std::string what = std::to_string(config.axes.size()) + " simulated encoders keep " +
                             mib(edge_bytes) + " of edge tables (32 bytes per line): at most " +
                             mib(limits::kMaxEdgeTableBytes) + "; fewer lines or fewer axes";
    if (root.has("axes")) root.fail_at("axes", what);
    card.fail_at("lines", what);
  }
  config.dds = read_dds_settings(root.optional_child("dds"));
  if (!config.dds.per_period()) {
    // Every axis and estimator is an instance of the estimates topic; beyond the topic's
    // limit Fast DDS refuses the writes, and estimates would silently not arrive.
    std::uint64_t instances = 0;
    for (const AxisEntry& axis : config.axes) instances += axis.estimators.size();
    if (instances > limits::kMaxTopicInstances) {
      const std::string what = std::to_string(config.axes.size()) + " axes with " +
                               std::to_string(instances) +
                               " estimators in all are as many instances of the estimates topic "
                               "(dds.samples: per_axis): at most " +
                               std::to_string(limits::kMaxTopicInstances) +
                               "; use dds.samples: per_period, fewer axes or fewer estimators";
      if (root.has("axes")) root.fail_at("axes", what);
      root.fail(what);
    }
  }
  // Keys of `compare`, which shares this file.
  for (const char* key : {"reference", "warmup_s", "baseline", "scenarios", "sweep"}) {
    root.mark_used(key);
  }
  root.reject_unknown();
  return config;
}

}  // namespace edgestamp
