// Runs one scenario of a comparison: the card's batches through the register decoder into
// every estimator, loaded from the plugin exactly as the runtime loads them, in simulated
// time (no wall clock), and the errors against the reference.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/estimator.hpp"

namespace edgestamp {

// RMS and maximum absolute error of position, velocity, acceleration (index 0, 1, 2).
struct ErrorMetrics {
  std::size_t samples = 0;
  std::array<double, 3> rms{};
  std::array<double, 3> max{};
};

struct EstimatorRun {
  std::string name;
  // The plugin that made it: its own `plugin:` or the command's. Alive as long as the
  // config and the command's library are.
  const PluginLibrary* plugin = nullptr;
  // What the host filled in that the config left out (rate_hz: the card's), for
  // parameters.csv.
  std::vector<Parameter> host_parameters;
  std::vector<Estimate> estimates;  // positions in the card's frame (initial_position_rad)
  ErrorMetrics metrics;
  std::size_t not_valid = 0;  // samples without the VALID bit
  std::uint64_t events_rejected = 0;
};

// estimators[i] is config.estimators[i]'s run.
struct ScenarioRun {
  std::string name;
  std::vector<double> t_s;
  bool has_reference = false;
  std::vector<TruthSample> reference;  // exact truth, or the paper's filtered reference
  std::vector<EstimatorRun> estimators;
  std::uint64_t events = 0;
  std::uint64_t events_lost = 0;  // FIFO overflow reported by the card
  // A simulated card's true edge positions: entry e (0 <= e < counts_per_rev) is where edge e
  // sits minus e, in counts (sim::EncoderModel::edge_offsets_counts). Empty for a replay.
  std::vector<double> edge_offsets_counts;
};

ScenarioRun run_scenario(const ScenarioEntry& scenario, const CompareConfig& config,
                         const PluginLibrary& plugin);

}  // namespace edgestamp
