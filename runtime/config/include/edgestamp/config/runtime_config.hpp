// The configuration of the DDS nodes: the same YAML as `compare` (card, estimators) plus
// `axes` (several cards, one per axis) and `dds`. Keys only `compare` uses are ignored here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/dds_settings.hpp"
#include "edgestamp/config/estimator_config.hpp"

namespace edgestamp {

struct AxisEntry {
  std::uint32_t id;
  ConfigNode card;  // the base card with the axis' overrides merged in
};

struct RuntimeConfig {
  std::string file;
  std::string plugin;           // empty: next to the binary
  std::vector<AxisEntry> axes;  // `axes: N` or a list of {id, card}; default: one, id 0
  std::vector<EstimatorConfig> estimators;
  DdsSettings dds;
  double rate_hz = 1e3;  // controller rate of the base card: sets the deadline QoS
};

RuntimeConfig load_runtime_config(const ConfigNode& root);

}  // namespace edgestamp
