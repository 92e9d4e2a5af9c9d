// A recording's replay.yaml, run scenario by scenario exactly as `compare` runs it: what the
// recorder tests compare with the host's live estimates.
#pragma once

#include <map>
#include <string>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/plugin_loader.hpp"

namespace edgestamp::test {

// Every scenario of a replay configuration, run as `compare` runs it.
inline std::map<std::string, ScenarioRun> replay(const std::string& config_path) {
  const CompareConfig config = load_compare_config(ConfigNode::load_file(config_path));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  std::map<std::string, ScenarioRun> runs;
  for (const ScenarioEntry& scenario : config.scenarios) {
    runs.emplace(scenario.name, run_scenario(scenario, config, *plugin));
  }
  return runs;
}

}  // namespace edgestamp::test
