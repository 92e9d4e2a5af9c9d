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
  // The axis's own `estimators`, or the top-level list; calibration_file resolved for it.
  std::vector<EstimatorConfig> estimators;
};

struct RuntimeConfig {
  std::string file;
  std::string plugin;           // empty: next to the binary
  std::vector<AxisEntry> axes;  // `axes: N` or a list of {id, card, estimators}; default: id 0
  // The top-level list: every axis's unless it has its own, and an unconfigured axis's.
  std::vector<EstimatorConfig> estimators;
  DdsSettings dds;
  double rate_hz = 1e3;  // controller rate of the base card: sets the deadline QoS
};

RuntimeConfig load_runtime_config(const ConfigNode& root);

// The estimators of axis `id`: its configured list, or for an axis the configuration does
// not list (one that appears later), the top-level list with calibration files resolved.
std::vector<EstimatorConfig> estimators_of(const RuntimeConfig& config, std::uint32_t id);

// "axis 3", as messages and {axis} in calibration_file name an axis.
std::string axis_name(std::uint32_t id);

}  // namespace edgestamp
