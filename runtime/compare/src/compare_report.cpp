#include "edgestamp/compare/compare_report.hpp"

#include <filesystem>

#include "edgestamp/compare/output_files.hpp"
#include "edgestamp/compare/ranking.hpp"
#include "edgestamp/compare/tuning.hpp"
#include "edgestamp/core/error.hpp"
#include "report_io.hpp"

namespace edgestamp {

namespace {

// Reduction of the RMS error relative to the baseline: +54 % means 54 % smaller.
std::string improvement(double rms, double baseline_rms) {
  if (!(baseline_rms > 0.0)) return "-";
  const double ratio = rms / baseline_rms;
  if (ratio > 10.0) return format("%.0fx worse", ratio);  // a percentage would read -25000 %
  return format("%+.1f%%", 100.0 * (1.0 - ratio));
}

// `skip` is the σ the estimator reports in effect (it changes over time with skip: auto);
// `with_skip` false leaves it empty, for the reference.
void write_trace(const std::filesystem::path& path, const std::vector<double>& t_s,
                 const std::vector<Estimate>& estimates, bool with_skip) {
  File file(path);
  file.line("sample,t,position,velocity,acceleration,status,skip");
  for (std::size_t k = 0; k < estimates.size(); ++k) {
    const Estimate& e = estimates[k];
    file.line(std::to_string(k) + "," + exact(t_s[k]) + "," + exact(e.position) + "," +
              exact(e.velocity) + "," + exact(e.acceleration) + "," + std::to_string(e.status) +
              "," + (with_skip ? std::to_string(e.skip) : std::string()));
  }
  file.close();
}

// edge,true_offset_counts: see ScenarioRun::edge_offsets_counts.
void write_edge_errors(const std::filesystem::path& path, const std::vector<double>& offsets) {
  File file(path);
  file.line("edge,true_offset_counts");
  for (std::size_t e = 0; e < offsets.size(); ++e) {
    file.line(std::to_string(e) + "," + exact(offsets[e]));
  }
  file.close();
}

// Whether `estimator` (an index into config.estimators) gets a trace file in `run`.
bool traced(const CompareConfig& config, const std::vector<GroupChoice>& choices,
            std::size_t estimator) {
  if (config.traces == Traces::kAll) return true;
  for (const GroupChoice& c : choices) {
    if (c.group == config.estimators[estimator].group) {
      // Untuned estimators always; a tuned group's chosen variant (or all of them when none
      // could be chosen, which happens only without a reference).
      return c.variants.size() == 1 || c.chosen == estimator || c.chosen == kNoVariant;
    }
  }
  return true;
}

}  // namespace

void print_table(std::FILE* out, const CompareConfig& config,
                 const std::vector<ScenarioRun>& runs) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"scenario", "estimator", "rms pos", "rms vel", "rms acc", "max pos", "max vel",
                  "max acc", "vel vs " + config.baseline, "acc vs " + config.baseline});
  rows.push_back({"", "", "[rad]", "[rad/s]", "[rad/s2]", "[rad]", "[rad/s]", "[rad/s2]", "", ""});
  for (const ScenarioRun& run : runs) {
    // The baseline may be a tuned estimator: its chosen variant in this scenario.
    const std::size_t baseline_index = resolve_estimator(config, run, config.baseline);
    for (const EstimatorRun& e : run.estimators) {
      if (!run.has_reference || baseline_index == kNoVariant) {
        rows.push_back({run.name, e.name, "-", "-", "-", "-", "-", "-", "-", "-"});
        continue;
      }
      const auto& m = e.metrics;
      const auto& baseline = run.estimators[baseline_index].metrics;
      rows.push_back({run.name, e.name, format("%.3e", m.rms[0]), format("%.3e", m.rms[1]),
                      format("%.3e", m.rms[2]), format("%.3e", m.max[0]), format("%.3e", m.max[1]),
                      format("%.3e", m.max[2]), improvement(m.rms[1], baseline.rms[1]),
                      improvement(m.rms[2], baseline.rms[2])});
    }
  }
  print_aligned(out, rows, 2);
}

void print_plugins(std::FILE* out, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs) {
  if (runs.empty()) return;
  // Every scenario creates its estimators from the same plugins: the first run says which.
  std::vector<std::pair<std::string, const PluginLibrary*>> uses;
  for (std::size_t i = 0; i < config.estimators.size() && i < runs[0].estimators.size(); ++i) {
    uses.emplace_back(config.estimators[i].group, runs[0].estimators[i].plugin);
  }
  std::fprintf(out, "Estimators by plugin\n");
  for (const std::string& line : plugin_lines(uses)) std::fprintf(out, "  %s\n", line.c_str());
}

void print_report(std::FILE* out, const CompareConfig& config,
                  const std::vector<ScenarioRun>& runs) {
  // A tune grid would make the full table mostly grid points: summary.csv has them all.
  if (!config.tuned) {
    print_table(out, config, runs);
    std::fprintf(out, "\n");
  }
  print_plugins(out, config, runs);
  std::fprintf(out, "\n");
  const std::vector<ScenarioRanking> rankings = rank_scenarios(config, runs);
  if (rankings.empty()) {
    std::fprintf(out, "no ranking: no scenario has a reference to measure errors against\n");
    return;
  }
  print_ranking(out, rankings, overall_ranking(rankings));
}

void write_results(const std::string& dir, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw Error(dir + ": cannot create the output directory: " + error.message());

  File summary(fs::path(dir) / output::kSummary);
  summary.line(
      "scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
      "max_velocity,max_acceleration");
  for (const ScenarioRun& run : runs) {
    for (const EstimatorRun& e : run.estimators) {
      const auto& m = e.metrics;
      std::string line =
          field(run.name) + "," + field(e.name) + "," + std::to_string(e.estimates.size());
      for (double v : {m.rms[0], m.rms[1], m.rms[2], m.max[0], m.max[1], m.max[2]}) {
        line += "," + (run.has_reference ? number(v) : std::string());
      }
      summary.line(line);
    }
  }
  summary.close();

  File parameters(fs::path(dir) / output::kParameters);
  // `plugin` was added last (issue 15): readers of the first four columns keep working.
  parameters.line("scenario,estimator,key,value,plugin");
  for (std::size_t s = 0; s < runs.size(); ++s) {
    for (const auto& [key, value] : config.scenarios[s].parameters) {
      parameters.line(field(runs[s].name) + ",," + field(key) + "," + field(value) + ",");
    }
    for (std::size_t i = 0; i < config.estimators.size(); ++i) {
      const EstimatorEntry& e = config.estimators[i];
      const PluginLibrary* plugin =
          i < runs[s].estimators.size() ? runs[s].estimators[i].plugin : nullptr;
      const std::string plugin_field = plugin != nullptr ? field(plugin->path()) : "";
      for (const auto& [key, value] : e.parameters) {
        parameters.line(field(runs[s].name) + "," + field(e.spec.name) + "," + field(key) + "," +
                        field(value) + "," + plugin_field);
        // An alias (type: recommended) names what it ran as: the default changes over time.
        const std::string target =
            key == "strategy" && plugin != nullptr ? plugin->alias_target(value) : "";
        if (!target.empty()) {
          parameters.line(field(runs[s].name) + "," + field(e.spec.name) + ",resolves_to," +
                          field(target) + "," + plugin_field);
        }
      }
      if (i < runs[s].estimators.size()) {
        for (const Parameter& p : runs[s].estimators[i].host_parameters) {
          parameters.line(field(runs[s].name) + "," + field(e.spec.name) + "," + field(p.key) +
                          "," + field(p.value) + "," + plugin_field);
        }
      }
    }
  }
  parameters.close();

  const std::vector<ScenarioRanking> rankings = rank_scenarios(config, runs);
  write_ranking(dir, rankings, overall_ranking(rankings));
  if (config.tuned) write_tuning(fs::path(dir) / output::kTuning, config, runs);

  for (const ScenarioRun& run : runs) {
    const fs::path scenario_dir = fs::path(dir) / run.name;
    fs::create_directories(scenario_dir, error);
    if (error) throw Error(scenario_dir.string() + ": cannot create: " + error.message());
    const std::vector<GroupChoice> choices = choose_variants(config, run);
    for (std::size_t i = 0; i < run.estimators.size(); ++i) {
      if (!traced(config, choices, i)) continue;
      const EstimatorRun& e = run.estimators[i];
      write_trace(scenario_dir / (e.name + std::string(output::kTraceExtension)), run.t_s,
                  e.estimates, true);
    }
    if (!run.edge_offsets_counts.empty()) {
      write_edge_errors(scenario_dir / output::kEdgeErrors, run.edge_offsets_counts);
    }
    if (run.has_reference) {
      std::vector<Estimate> reference;
      reference.reserve(run.reference.size());
      for (const TruthSample& t : run.reference) {
        reference.push_back({t.position_rad, t.velocity_rad_s, t.acceleration_rad_s2, 0, 0, 0, 0});
      }
      write_trace(scenario_dir / output::kReference, run.t_s, reference, false);
    }
  }
}

}  // namespace edgestamp
