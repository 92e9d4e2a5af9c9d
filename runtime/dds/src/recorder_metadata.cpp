// RecordingWriter's YAML files: the replay configurations `compare` runs and recording.yaml,
// what was recorded and what was not.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "edgestamp/dds/recorder.hpp"
#include "recorder_files.hpp"

namespace edgestamp {

namespace {

// Truth may trail its batches by what was in flight when the recorder stopped; a segment
// whose truth ends at most this many samples early is replayed up to its last truth row.
constexpr std::uint64_t kTruthLagSamples = 100;

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);  // reads back as the same double
  return text;
}

// The estimators the host runs on axis `id`: the axis's own list in `axes:`, or the top-level
// one; without calibration_file, which a replay must neither read (it would not start from
// what the live host started from unless the table is the same) nor overwrite.
YAML::Node estimators_for(const YAML::Node& root, const std::string& config, std::uint32_t id,
                          std::size_t& dropped) {
  YAML::Node list = root["estimators"];
  const YAML::Node axes = root["axes"];
  if (axes && axes.IsSequence()) {
    for (const YAML::Node& entry : axes) {
      if (!entry.IsMap() || !entry["id"] || !entry["estimators"]) continue;
      try {
        if (entry["id"].as<std::uint32_t>() == id) list = entry["estimators"];
      } catch (const YAML::Exception&) {
        // Not a number: the configuration loader refused it already.
      }
    }
  }
  YAML::Node copy = list ? YAML::Clone(list) : YAML::Node(YAML::NodeType::Sequence);
  if (copy.IsSequence()) {
    for (YAML::Node entry : copy) {
      if (!entry.IsMap()) continue;
      if (entry["calibration_file"]) {
        entry.remove("calibration_file");
        ++dropped;
      }
      // An estimator's own plugin is relative to its configuration's folder, which the
      // replay's is not: made absolute.
      const YAML::Node plugin = entry["plugin"];
      if (plugin && plugin.IsScalar() && std::filesystem::path(plugin.Scalar()).is_relative()) {
        entry["plugin"] = (std::filesystem::path(config).parent_path() / plugin.Scalar())
                              .lexically_normal()
                              .string();
      }
    }
  }
  return copy;
}

struct Scenario {
  const RecordedSegment* segment;
  std::uint64_t samples;
  bool truth;
};

Scenario replayable(const RecordedSegment& s) {
  Scenario r{&s, s.flushed_samples, false};
  if (s.flushed_truth >= s.flushed_samples) {
    r.truth = s.flushed_truth > 0;
  } else if (s.flushed_truth > 0 && s.flushed_samples - s.flushed_truth <= kTruthLagSamples) {
    r.truth = true;
    r.samples = s.flushed_truth;
  }
  return r;
}

void emit_card(YAML::Emitter& out, const std::string& dir, const Scenario& r) {
  const RecordedSegment& s = *r.segment;
  out << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << "replay";
  out << YAML::Key << "events" << YAML::Value << dir + "/" + s.events_file;
  if (r.truth) out << YAML::Key << "truth" << YAML::Value << dir + "/" + s.truth_file;
  out << YAML::Key << "clock_hz" << YAML::Value << exact(s.card.clock_hz);
  out << YAML::Key << "counter_bits" << YAML::Value << s.card.widths.counter_bits;
  out << YAML::Key << "timestamp_bits" << YAML::Value << s.card.widths.timestamp_bits;
  out << YAML::Key << "counts_per_rev" << YAML::Value << exact(s.card.counts_per_rev);
  out << YAML::Key << "rate_hz" << YAML::Value << exact(s.card.rate_hz);
  out << YAML::Key << "first_sample_ticks" << YAML::Value << std::to_string(s.first_sample_ticks);
  out << YAML::Key << "initial_count" << YAML::Value << std::to_string(s.initial_count);
  out << YAML::Key << "initial_position_rad" << YAML::Value << exact(s.card.initial_position_rad);
  out << YAML::Key << "samples" << YAML::Value << std::to_string(r.samples);
  if (s.fifo_depth > 0) {
    out << YAML::Key << "fifo_depth" << YAML::Value << std::to_string(s.fifo_depth);
  }
  out << YAML::EndMap;
}

std::string replay_yaml(const RecordOptions& options, const YAML::Node& estimators,
                        const std::vector<Scenario>& scenarios) {
  YAML::Emitter out;
  out << YAML::Comment(
      "Written by `edgestamp record` from " + options.source_config +
      ": the recorded batches as replay cards, one scenario per axis (and per segment after a "
      "gap; recording.yaml lists them). Run: edgestamp compare THIS_FILE");
  out << YAML::BeginMap;
  if (!options.plugin.empty()) out << YAML::Key << "plugin" << YAML::Value << options.plugin;
  // What the configuration says about comparing (a file used for both compare and the nodes).
  for (const char* key : {"warmup_s", "baseline"}) {
    const YAML::Node value = options.source[key];
    if (value && value.IsScalar()) out << YAML::Key << key << YAML::Value << value.Scalar();
  }
  out << YAML::Key << "card" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "type"
      << YAML::Value << "replay" << YAML::EndMap;
  out << YAML::Key << "estimators" << YAML::Value << estimators;
  out << YAML::Key << "scenarios" << YAML::Value << YAML::BeginSeq;
  for (const Scenario& r : scenarios) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.segment->scenario;
    out << YAML::Key << "card" << YAML::Value;
    emit_card(out, options.out_dir, r);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void emit_count(YAML::Emitter& out, const char* key, std::uint64_t value) {
  out << YAML::Key << key << YAML::Value << std::to_string(value);
}

}  // namespace

void RecordingWriter::write_metadata(bool complete) {
  // Replay configurations: one per distinct estimator list (compare runs one list on every
  // scenario); the lowest axis's is replay.yaml, any other replay_axis<N>.yaml.
  std::size_t dropped_calibration = 0;
  struct Config {
    std::string file;
    YAML::Node estimators;
    std::vector<Scenario> scenarios;
  };
  std::vector<Config> configs;
  std::map<std::uint32_t, std::string> config_of_axis;
  for (const auto& [id, a] : axes_) {
    std::vector<Scenario> scenarios;
    for (const RecordedSegment& s : a.segments) {
      if (s.flushed_samples > 0) scenarios.push_back(replayable(s));
    }
    if (scenarios.empty()) continue;
    std::size_t dropped = 0;
    YAML::Node estimators = estimators_for(options_.source, options_.source_config, id, dropped);
    const std::string text = YAML::Dump(estimators);
    Config* config = nullptr;
    for (Config& c : configs) {
      if (YAML::Dump(c.estimators) == text) config = &c;
    }
    if (config == nullptr) {
      dropped_calibration += dropped;
      const std::string name =
          configs.empty() ? "replay.yaml" : "replay_axis" + std::to_string(id) + ".yaml";
      configs.push_back({name, estimators, {}});
      config = &configs.back();
    }
    config->scenarios.insert(config->scenarios.end(), scenarios.begin(), scenarios.end());
    config_of_axis[id] = config->file;
  }
  for (const Config& c : configs) {
    write_atomically(options_.out_dir + "/" + c.file,
                     replay_yaml(options_, c.estimators, c.scenarios));
  }

  YAML::Emitter out;
  out << YAML::Comment(
      "edgestamp record: what was recorded and what was not (docs/runtime.md, "
      "\"Recording\")");
  out << YAML::BeginMap;
  out << YAML::Key << "complete" << YAML::Value << complete;
  out << YAML::Key << "source_config" << YAML::Value << options_.source_config;
  out << YAML::Key << "started_utc" << YAML::Value << started_utc_;
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.3f", elapsed_s());
  out << YAML::Key << "recorded_s" << YAML::Value << seconds;
  out << YAML::Key << "layout" << YAML::Value << options_.layout;
  out << YAML::Key << "across_a_gap" << YAML::Value
      << "the segment ends; the next batch starts a new scenario (axis<N>_from<SEQ>) whose "
         "estimators start afresh, as the host's do after a gap, its position carried over by "
         "the counter's step";
  out << YAML::Key << "fifo_overflow" << YAML::Value
      << "a sample whose FIFO lost N events gets N stand-in rows (its first kept event's "
         "registers) before its kept events, and the scenario card.fifo_depth = the depth the "
         "card kept: the replay drops the stand-ins again and reports the same overflow_count "
         "(EVENTS_LOST). overflow_not_replayed counts samples where that was not possible";
  if (dropped_calibration > 0) {
    out << YAML::Key << "calibration_files_dropped" << YAML::Value
        << std::to_string(dropped_calibration);
  }
  emit_count(out, "truth_ignored", truth_ignored_);
  out << YAML::Key << "axes" << YAML::Value << YAML::BeginSeq;
  for (const auto& [id, a] : axes_) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << std::to_string(id);
    const auto config = config_of_axis.find(id);
    if (config != config_of_axis.end()) {
      out << YAML::Key << "replay" << YAML::Value << config->second;
    }
    emit_count(out, "first_sequence", a.first_sequence);
    emit_count(out, "last_sequence", a.last_sequence);
    emit_count(out, "batches", a.batches);
    emit_count(out, "events", a.events);
    emit_count(out, "gaps", a.gap_count);
    emit_count(out, "missing", a.missing);
    out << YAML::Key << "gap_list" << YAML::Value << YAML::BeginSeq;
    for (const RecordedGap& g : a.gaps) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "first" << YAML::Value
          << std::to_string(g.first) << YAML::Key << "last" << YAML::Value << std::to_string(g.last)
          << YAML::EndMap;
    }
    out << YAML::EndSeq;
    emit_count(out, "runs", a.runs);
    emit_count(out, "repeated", a.repeated);
    emit_count(out, "refused", a.refused);
    emit_count(out, "register_files", a.register_files);
    emit_count(out, "card_changes", a.card_changes);
    emit_count(out, "not_recorded", a.not_recorded);
    emit_count(out, "overflow_batches", a.overflow_batches);
    emit_count(out, "events_lost", a.events_lost);
    emit_count(out, "overflow_not_replayed", a.overflow_not_replayed);
    emit_count(out, "count_mismatches", a.count_mismatches);
    emit_count(out, "misbinned_events", a.misbinned_events);
    emit_count(out, "truth_received", a.truth_seen);
    out << YAML::Key << "segments" << YAML::Value << YAML::BeginSeq;
    for (const RecordedSegment& s : a.segments) {
      const Scenario r = replayable(s);
      out << YAML::BeginMap;
      out << YAML::Key << "scenario" << YAML::Value << s.scenario;
      emit_count(out, "first_sequence", s.first_sequence);
      emit_count(out, "samples", s.flushed_samples);
      emit_count(out, "replayed_samples", r.samples);
      emit_count(out, "events", s.events);
      emit_count(out, "stand_in_rows", s.stand_in_rows);
      emit_count(out, "fifo_depth", s.fifo_depth);
      out << YAML::Key << "events_file" << YAML::Value << s.events_file;
      emit_count(out, "truth_rows", s.flushed_truth);
      if (r.truth) out << YAML::Key << "truth_file" << YAML::Value << s.truth_file;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  write_atomically(options_.out_dir + "/recording.yaml", std::string(out.c_str()) + "\n");
}

}  // namespace edgestamp
