// `edgestamp record CONFIG --out DIR [--seconds S] [--axes LIST]`: what a live card publishes,
// as replay logs and a `compare` configuration (docs/runtime.md, "Recording").
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/recorder.hpp"
#include "stop_signal.hpp"

namespace edgestamp {
namespace {

struct RecordCliOptions {
  std::string config;
  std::string out;
  double seconds = 0.0;  // 0: until SIGINT, SIGTERM or SIGHUP
  std::string axes;      // "0,2"; empty: every axis seen
  int domain_id = -1;
  std::string transport;
  double teardown_s = kTeardownDeadlineS;
  std::vector<std::string> overrides;  // --set
};

// How often the files are brought up to date: what a killed recorder can lose at most.
constexpr double kFlushEveryS = 0.5;

std::vector<std::uint32_t> parse_axes(const std::string& text) {
  std::vector<std::uint32_t> axes;
  if (text.empty()) return axes;
  const auto refuse = [&] {
    return Error("--axes " + in_quotes(text) +
                 ": give axis ids (0 to 4294967295) separated by commas, e.g. 0,2");
  };
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    if (item.empty() || item.size() > 10 ||
        item.find_first_not_of("0123456789") != std::string::npos) {
      throw refuse();
    }
    const unsigned long long id = std::stoull(item);
    if (id > 4294967295ULL) throw refuse();
    axes.push_back(static_cast<std::uint32_t>(id));
    at = comma + 1;
  }
  return axes;
}

// One line to stderr and exit 1: the recording failed while it ran (a full disk), not its
// configuration.
[[noreturn]] void fail_at_run_time(const std::string& what) {
  std::fprintf(stderr, "edgestamp: error: %s\n", escaped(what, 1024).c_str());
  throw ReportedRuntimeFailure();
}

std::string plural(std::uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

void report(const std::map<std::uint32_t, RecordedAxis>& axes) {
  for (const auto& [id, a] : axes) {
    if (a.batches == 0 && a.refused == 0) continue;  // truth only: warned below
    std::string line = "record: axis " + std::to_string(id) + ": " +
                       plural(a.batches, "sample", "samples") + " (sequences " +
                       std::to_string(a.first_sequence) + " to " + std::to_string(a.last_sequence) +
                       "), " + plural(a.events, "event", "events");
    if (a.gap_count == 0) {
      line += ", no gaps";
    } else {
      const RecordedGap& g = a.gaps.front();
      line += ", " + plural(a.gap_count, "gap", "gaps") + ": " +
              plural(a.missing, "batch", "batches") + " missing (first gap: sequences " +
              std::to_string(g.first) + " to " + std::to_string(g.last) + "); replayed as " +
              plural(a.segments.size(), "segment", "segments");
    }
    std::printf("%s\n", line.c_str());
  }
  for (const auto& [id, a] : axes) {
    const std::string axis = "axis " + std::to_string(id) + ": ";
    if (a.batches == 0 && a.refused == 0) {
      std::fprintf(stderr, "edgestamp: warning: %sground truth but no batches received\n",
                   axis.c_str());
    }
    if (a.events_lost > 0) {
      std::fprintf(stderr,
                   "edgestamp: warning: %sthe card's FIFO dropped %llu events in %llu batches "
                   "(recording.yaml: events_lost); the replay drops them too, as stand-in rows, "
                   "in all but %llu of those batches\n",
                   axis.c_str(), static_cast<unsigned long long>(a.events_lost),
                   static_cast<unsigned long long>(a.overflow_batches),
                   static_cast<unsigned long long>(a.overflow_not_replayed));
    }
    if (a.refused > 0) {
      std::fprintf(stderr,
                   "edgestamp: warning: %s%llu batches not recorded: a replay cannot hold them "
                   "(%llu register files of hardware skip; the rest invalid)\n",
                   axis.c_str(), static_cast<unsigned long long>(a.refused),
                   static_cast<unsigned long long>(a.register_files));
    }
    if (a.not_recorded > 0) {
      std::fprintf(stderr,
                   "edgestamp: warning: %s%llu batches not recorded: the stream broke into more "
                   "than %zu segments\n",
                   axis.c_str(), static_cast<unsigned long long>(a.not_recorded), kMaxSegments);
    }
    if (a.repeated > 0) {
      std::fprintf(stderr,
                   "edgestamp: warning: %s%llu batches repeated or out of order: not "
                   "recorded\n",
                   axis.c_str(), static_cast<unsigned long long>(a.repeated));
    }
    if (a.runs > 1) {
      std::fprintf(stderr,
                   "edgestamp: warning: %sthe card restarted %llu times (its sequence back at "
                   "0): each run is a scenario of its own (axis%u_run2, ...)\n",
                   axis.c_str(), static_cast<unsigned long long>(a.runs - 1), id);
    }
    if (a.count_mismatches > 0 || a.misbinned_events > 0) {
      std::fprintf(stderr,
                   "edgestamp: warning: %s%llu samples whose count is not their last event's, "
                   "%llu events a replay puts into another sample: those samples replay "
                   "differently\n",
                   axis.c_str(), static_cast<unsigned long long>(a.count_mismatches),
                   static_cast<unsigned long long>(a.misbinned_events));
    }
  }
}

void run_record(const RecordCliOptions& options) {
  const auto& stop = stop_requested();  // first: a signal during start-up stops cleanly too
  const ConfigNode root = ConfigNode::load_file(options.config, options.overrides);
  RuntimeConfig config = load_runtime_config(root);
  if (options.domain_id >= 0) config.dds.domain_id = options.domain_id;
  if (!options.transport.empty()) config.dds.transport = parse_transport(options.transport);
  RecordOptions record;
  record.axes = parse_axes(options.axes);
  record.out_dir = prepare_recording_dir(options.out);
  std::error_code ec;
  record.source_config = std::filesystem::absolute(options.config, ec).lexically_normal().string();
  record.source = root.yaml();
  // As the host resolves it (against the config's folder), made absolute: the replay then
  // loads the same plugin from anywhere.
  if (!config.plugin.empty()) {
    record.plugin = std::filesystem::absolute(config.plugin, ec).lexically_normal().string();
  }
  record.layout = config.dds.per_period() ? "per_period" : "per_axis";
  const std::string dir = record.out_dir;
  bool calibrated = false;
  for (const EstimatorConfig& e : config.estimators) calibrated |= !e.calibration_file.empty();
  for (const AxisEntry& axis : config.axes) {
    for (const EstimatorConfig& e : axis.estimators) calibrated |= !e.calibration_file.empty();
  }
  if (calibrated) {
    std::fprintf(stderr,
                 "edgestamp: warning: the replay's estimators leave calibration_file out: a "
                 "replay must not overwrite the host's tables, and starts unlearned (the host "
                 "may not have)\n");
  }

  DdsContext dds(config.dds, "edgestamp_record", config.rate_hz);
  Recorder recorder(config, dds, std::move(record));
  const TeardownDeadline deadline(options.teardown_s);
  if (options.seconds > 0.0) {
    std::fprintf(stderr, "record: recording into %s for %g s\n", dir.c_str(), options.seconds);
  } else {
    std::fprintf(stderr, "record: recording into %s until SIGINT or SIGTERM\n", dir.c_str());
  }
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto until = start + std::chrono::duration<double>(options.seconds);
  auto next_flush = start + std::chrono::duration<double>(kFlushEveryS);
  while (!stop.load() && (options.seconds <= 0.0 || clock::now() < until)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (clock::now() < next_flush) continue;
    next_flush += std::chrono::duration<double>(kFlushEveryS);
    try {
      recorder.flush(false);
    } catch (const Error& e) {
      fail_at_run_time(e.what());
    }
  }
  recorder.wait_for_truth(0.5);
  try {
    recorder.flush(true);
  } catch (const Error& e) {
    fail_at_run_time(e.what());
  }
  const auto axes = recorder.axes();
  report(axes);
  std::uint64_t batches = 0;
  for (const auto& [id, a] : axes) batches += a.batches;
  for (const std::uint32_t id : parse_axes(options.axes)) {
    if (axes.count(id) == 0) {
      std::fprintf(stderr, "edgestamp: warning: axis %u: nothing received\n", id);
    }
  }
  if (batches == 0) {
    char waited[32];
    std::snprintf(waited, sizeof waited, "%.1f",
                  std::chrono::duration<double>(clock::now() - start).count());
    fail_at_run_time(std::string("no batches received in ") + waited + " s on domain " +
                     std::to_string(config.dds.domain_id) + ": nothing recorded (" + dir +
                     "/recording.yaml says so)");
  }
  std::printf("record: %s/recording.yaml; replay with: edgestamp compare %s/replay.yaml\n",
              dir.c_str(), dir.c_str());
}

}  // namespace
}  // namespace edgestamp

void add_record_command(CLI::App& app) {
  auto options = std::make_shared<edgestamp::RecordCliOptions>();
  CLI::App* r = app.add_subcommand(
      "record", "Record what a card publishes as replay logs and a compare configuration");
  r->add_option("config", options->config, "YAML configuration (the card's and host's)")
      ->required();
  r->add_option("--out", options->out, "New or empty directory for the recording")->required();
  r->add_option("--seconds", options->seconds, "Record time (default: until SIGINT/SIGTERM)")
      ->check(edgestamp::positive_seconds());
  r->add_option("--axes", options->axes, "Only these axes, e.g. 0,2 (default: every axis seen)");
  r->add_option("--domain", options->domain_id, "DDS domain id (overrides the config)")
      ->check(edgestamp::domain_id_check());
  r->add_option("--transport", options->transport, "shm, udp or intraprocess")
      ->check(CLI::IsMember(edgestamp::command_line_transports()));
  r->add_option("--teardown-timeout", options->teardown_s,
                "Seconds Fast DDS's teardown may take after the report (default 5)")
      ->check(edgestamp::positive_seconds());
  edgestamp::add_set_option(*r, options->overrides);
  r->callback([options] { edgestamp::run_record(*options); });
}
