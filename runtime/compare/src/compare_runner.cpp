#include "edgestamp/compare/compare_runner.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "compare_limits.hpp"
#include "edgestamp/compare/paper_reference.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/encoder_identity.hpp"
#include "edgestamp/config/limits.hpp"
#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "edgestamp/sim/replay_card.hpp"
#include "edgestamp/sim/simulated_card.hpp"

namespace edgestamp {

namespace {

// The plugin names the key it refuses ("key 'skip' = ..."); a value that came from a sweep or
// tune list is the list's mistake, so the message points there instead of at the entry.
std::string where_written(const EstimatorEntry& entry, const std::string& message) {
  for (const auto& [key, where] : entry.key_locations) {
    if (message.find("key '" + key + "'") != std::string::npos) return where;
  }
  return entry.location;
}

std::vector<std::unique_ptr<Estimator>> create_estimators(const CompareConfig& config,
                                                          const PluginLibrary& plugin,
                                                          const CardProperties& card) {
  std::vector<std::unique_ptr<Estimator>> estimators;
  for (const EstimatorEntry& entry : config.estimators) {
    try {
      estimators.push_back(plugin_of(entry, plugin)
                               .create_for_host(entry.spec.name, entry.spec.strategy,
                                                estimator_axis(card), entry.spec.parameters,
                                                card.rate_hz));
    } catch (const Error& e) {
      throw Error(where_written(entry, e.what()) + e.what());
    }
  }
  return estimators;
}

std::vector<TruthSample> paper_reference_of(const std::vector<TruthSample>& truth, double rate_hz) {
  std::vector<double> positions;
  positions.reserve(truth.size());
  for (const TruthSample& t : truth) positions.push_back(t.position_rad);
  const ReferenceSignals reference = paper_reference(positions, rate_hz);
  std::vector<TruthSample> out(truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    out[k] = {reference.position_rad[k], reference.velocity_rad_s[k],
              reference.acceleration_rad_s2[k]};
  }
  return out;
}

ErrorMetrics error_metrics(const std::vector<Estimate>& estimates,
                           const std::vector<TruthSample>& reference,
                           const std::vector<double>& t_s, double warmup_s) {
  ErrorMetrics m;
  std::array<double, 3> sum_squares{};
  for (std::size_t k = 0; k < estimates.size(); ++k) {
    if (t_s[k] < warmup_s) continue;
    const std::array<double, 3> error{estimates[k].position - reference[k].position_rad,
                                      estimates[k].velocity - reference[k].velocity_rad_s,
                                      estimates[k].acceleration - reference[k].acceleration_rad_s2};
    for (std::size_t i = 0; i < 3; ++i) {
      sum_squares[i] += error[i] * error[i];
      m.max[i] = std::fmax(m.max[i], std::fabs(error[i]));
    }
    ++m.samples;
  }
  for (std::size_t i = 0; i < 3 && m.samples > 0; ++i) {
    m.rms[i] = std::sqrt(sum_squares[i] / static_cast<double>(m.samples));
  }
  return m;
}

// What a card will deliver, when it says: every card of this tree does; a driver may not.
std::optional<std::uint64_t> samples_of(const CounterCard& card) { return card.total_samples(); }

[[noreturn]] void too_many_samples(const ScenarioEntry& scenario, const std::string& count,
                                   std::size_t estimators) {
  char text[200];
  std::snprintf(text, sizeof text,
                "compare keeps at most %.3g samples with %zu estimator%s (%llu GiB of traces in "
                "memory until they are ranked)",
                max_compare_samples(estimators), estimators, estimators == 1 ? "" : "s",
                static_cast<unsigned long long>(limits::kMaxCompareTraceBytes >> 30));
  const bool replay = scenario.card.has("events");
  scenario.card.fail_at(replay ? "events" : "duration_s",
                        "scenario " + in_quotes(scenario.name) + ": the card delivers " + count +
                            " samples; " + text +
                            (replay ? ": set card.samples or split the log" : ": shorten the run"));
}

// compare keeps every sample until it has ranked them (edgestamp/config/limits.hpp). Loading
// the config checked what the keys say; a replay through the last event of its log is known
// only now, and a card that does not say is stopped when it reaches the limit.
std::size_t sample_limit(const ScenarioEntry& scenario, const CounterCard& card,
                         std::size_t estimators) {
  const double max = max_compare_samples(estimators);
  if (const auto known = samples_of(card); known && static_cast<double>(*known) > max) {
    too_many_samples(scenario, std::to_string(*known), estimators);
  }
  return static_cast<std::size_t>(max);
}

}  // namespace

ScenarioRun run_scenario(const ScenarioEntry& scenario, const CompareConfig& config,
                         const PluginLibrary& plugin) {
  const std::unique_ptr<CounterCard> card = make_card(scenario.card);
  const CardProperties& properties = card->properties();
  AxisChain chain(properties, create_estimators(config, plugin, properties));
  // Learned state (edge calibration tables) is the host's to keep: loaded before the first
  // update, saved after the last, one file per estimator and scenario. Each scenario is its
  // own encoder: a table is bound to the scenario's name and its card's identity.
  std::vector<LearnedStateFile> state_files;
  const std::string encoder = encoder_identity(scenario.card);
  for (const EstimatorEntry& entry : config.estimators) {
    state_files.push_back({calibration_path(entry, scenario.name),
                           {scenario.name, entry.spec.name, entry.spec.strategy,
                            properties.counts_per_rev, encoder}});
  }
  load_learned_state(chain, state_files);

  ScenarioRun run;
  run.name = scenario.name;
  if (const auto* simulated = dynamic_cast<const SimulatedCard*>(&card->underlying())) {
    run.edge_offsets_counts = simulated->encoder().edge_offsets_counts();
  }
  const std::size_t limit = sample_limit(scenario, *card, config.estimators.size());
  for (const EstimatorEntry& entry : config.estimators) {
    EstimatorRun& out = run.estimators.emplace_back();
    out.name = entry.spec.name;
    out.plugin = &plugin_of(entry, plugin);
    out.host_parameters =
        out.plugin->host_parameters(entry.spec.strategy, entry.spec.parameters, properties.rate_hz);
  }
  // Known counts are reserved: growth by doubling would need up to twice the memory.
  if (const auto known = samples_of(*card)) {
    run.t_s.reserve(*known);
    run.reference.reserve(*known);
    for (EstimatorRun& e : run.estimators) e.estimates.reserve(*known);
  }

  std::vector<Estimate> estimates(chain.size());
  RawBatch batch;
  bool have_truth = true;
  while (card->next(batch)) {
    // A replay card may deliver every event of a sample (fifo_depth 0): none is dropped here.
    chain.reserve_events(batch.events.size());
    const Sample& sample = chain.update(raw_sample(batch), estimates);
    run.events += sample.event_count;
    run.events_lost += sample.overflow_count;
    if (run.t_s.size() == limit) {
      too_many_samples(scenario, "more than " + std::to_string(limit), config.estimators.size());
    }
    run.t_s.push_back(batch.t_s);
    for (std::size_t i = 0; i < estimates.size(); ++i) {
      const Estimate& e = estimates[i];
      EstimatorRun& out = run.estimators[i];
      if ((e.status & status::kValid) == 0) ++out.not_valid;
      out.events_rejected += e.events_rejected;
      out.estimates.push_back(e);
    }
    have_truth = have_truth && batch.truth.has_value();
    if (have_truth) run.reference.push_back(*batch.truth);
  }

  save_learned_state(chain, state_files);

  run.has_reference = have_truth && !run.t_s.empty();
  if (!run.has_reference) {
    run.reference.clear();
    return run;
  }
  if (config.reference == Reference::kPaper) {
    run.reference = paper_reference_of(run.reference, properties.rate_hz);
  }
  for (EstimatorRun& e : run.estimators) {
    e.metrics = error_metrics(e.estimates, run.reference, run.t_s, config.warmup_s);
  }
  return run;
}

}  // namespace edgestamp
