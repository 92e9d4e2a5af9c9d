#include "edgestamp/compare/tuning.hpp"

#include <algorithm>
#include <cmath>

#include "report_io.hpp"

namespace edgestamp {

bool rankable(const ScenarioRun& run, const EstimatorRun& estimator) {
  const ErrorMetrics& m = estimator.metrics;
  return run.has_reference && m.samples > 0 && std::isfinite(m.rms[1]) && std::isfinite(m.rms[2]);
}

std::vector<GroupChoice> choose_variants(const CompareConfig& config, const ScenarioRun& run) {
  std::vector<GroupChoice> choices;
  for (const std::string& group : estimator_groups(config)) {
    GroupChoice choice{group, {}, kNoVariant};
    for (std::size_t i = 0; i < config.estimators.size(); ++i) {
      if (config.estimators[i].group != group) continue;
      choice.variants.push_back(i);
      const EstimatorRun& candidate = run.estimators[i];
      if (!rankable(run, candidate)) continue;
      if (choice.chosen == kNoVariant) {
        choice.chosen = i;
        continue;
      }
      const auto& best = run.estimators[choice.chosen].metrics.rms;
      const auto& rms = candidate.metrics.rms;
      if (rms[1] < best[1] || (rms[1] == best[1] && rms[2] < best[2])) choice.chosen = i;
    }
    choices.push_back(std::move(choice));
  }
  return choices;
}

std::size_t resolve_estimator(const CompareConfig& config, const ScenarioRun& run,
                              const std::string& name) {
  for (std::size_t i = 0; i < config.estimators.size(); ++i) {
    if (config.estimators[i].spec.name == name) return i;
  }
  for (const GroupChoice& choice : choose_variants(config, run)) {
    if (choice.group == name) return choice.chosen;
  }
  return kNoVariant;
}

bool at_grid_end(const CompareConfig& config, const GroupChoice& choice) {
  if (choice.chosen == kNoVariant) return false;
  const ParameterList& chosen = config.estimators[choice.chosen].tuned;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    // The grid's values of key k in grid order (variants repeat them for the other keys).
    std::vector<std::string> values;
    for (std::size_t i : choice.variants) {
      const std::string& value = config.estimators[i].tuned[k].second;
      if (std::find(values.begin(), values.end(), value) == values.end()) values.push_back(value);
    }
    if (values.size() >= 3 &&
        (chosen[k].second == values.front() || chosen[k].second == values.back())) {
      return true;
    }
  }
  return false;
}

std::string tuned_text(const EstimatorEntry& entry) {
  std::string text;
  for (const auto& [key, value] : entry.tuned) {
    text += (text.empty() ? "" : ",") + key + "=" + value;
  }
  return text;
}

void write_tuning(const std::filesystem::path& path, const CompareConfig& config,
                  const std::vector<ScenarioRun>& runs) {
  File file(path);
  file.line("scenario,estimator,variant,key,value,rms_velocity,rms_acceleration,chosen");
  for (const ScenarioRun& run : runs) {
    for (const GroupChoice& choice : choose_variants(config, run)) {
      for (std::size_t i : choice.variants) {
        const EstimatorEntry& entry = config.estimators[i];
        const EstimatorRun& e = run.estimators[i];
        const bool ok = rankable(run, e);
        for (const auto& [key, value] : entry.tuned) {
          file.line(field(run.name) + "," + field(entry.group) + "," + field(entry.spec.name) +
                    "," + field(key) + "," + field(value) + "," +
                    (ok ? number(e.metrics.rms[1]) : "") + "," +
                    (ok ? number(e.metrics.rms[2]) : "") + "," + (i == choice.chosen ? "1" : "0"));
        }
      }
    }
  }
  file.close();
}

}  // namespace edgestamp
