// `edgestamp latency [CONFIG]`: end-to-end latency of the DDS pipeline next to a raw Fast DDS
// relay, per transport, in the columns of Fast DDS's LatencyTest; with --zero-copy also the
// pipeline on data-sharing with loaned samples.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/benchmarks/latency_bench.hpp"
#include "edgestamp/core/error.hpp"
#include "real_time.hpp"
#include "stop_signal.hpp"

namespace edgestamp {
namespace {

struct LatencyCli {
  LatencyOptions options;
  std::vector<std::string> transports{"intraprocess", "shm", "udp"};
  int fifo = 0;  // SCHED_FIFO priority; 0: the default scheduler
  std::string json;
  std::string profile = "default";
};

// Percentiles beyond the sample count are just the maximum: below this, p99.99 says nothing.
constexpr std::size_t kSamplesForP9999 = 10000;

std::string cell(double value, const char* format = "%9.2f") {
  char text[32];
  if (!std::isfinite(value)) return "        -";
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string format_table(const LatencyReport& r) {
  std::string out;
  char line[256];
  // The description as a string: it outgrew a line buffer (cut, without its newline).
  out += "latency [us]: batch publish -> last of " + std::to_string(r.estimates_per_batch) +
         " estimates received, " +
         (r.rate_hz > 0.0 ? cell(r.rate_hz, "%.0f") + " Hz paced" : std::string("ping-pong")) +
         ", " + r.order + "\n";
  int width = 9;  // the path column, as wide as "pipeline-zero-copy" when that row is there
  for (const LatencyStats& s : r.rows) width = std::max(width, static_cast<int>(s.path.size()));
  std::snprintf(line, sizeof line, "%-*s %-13s %8s %6s %9s %9s %9s %9s %9s %9s %9s %9s %9s\n",
                width, "path", "transport", "samples", "lost", "stdev", "mean", "min", "p50", "p90",
                "p99", "p99.99", "max", "host p50");
  out += line;
  for (const LatencyStats& s : r.rows) {
    std::snprintf(line, sizeof line, "%-*s %-13s %8zu %6zu", width, s.path.c_str(),
                  s.transport.c_str(), s.samples, s.lost);
    out += line;
    for (double v : {s.stdev_us, s.mean_us, s.min_us, s.p50_us, s.p90_us, s.p99_us, s.p9999_us,
                     s.max_us, s.host_p50_us}) {
      out += " " + cell(v);
    }
    out += "\n";
  }
  for (const LatencyRatio& ratio : latency_ratios(r)) {
    out += "ratio " + ratio.path + "/" + ratio.baseline + " " + ratio.transport + ": p50 " +
           cell(ratio.p50, "%.2f") + ", p99 " + cell(ratio.p99, "%.2f") +
           " (median over block pairs " + cell(ratio.p99_block_median, "%.2f") + ")\n";
  }
  if (r.repeat > 1) {
    const auto text = [](const RatioSpread& s) {
      return cell(s.median, "%.2f") + " [" + cell(s.min, "%.2f") + ", " + cell(s.max, "%.2f") + "]";
    };
    out += "over " + std::to_string(r.repeat) + " repeats, median [min, max]:\n";
    for (const LatencyRatioSpread& s : latency_ratio_spreads(r)) {
      out += "  " + s.path + "/" + s.baseline + " " + s.transport + ": p50 " + text(s.p50) +
             ", p99 " + text(s.p99) + ", p99 per-block median " + text(s.p99_block_median) + "\n";
    }
  }
  std::snprintf(line, sizeof line, "domain %d, timeout %.3g s per sample, %s, run time %.1f s\n",
                r.domain_id, r.timeout_s,
                r.fifo_priority > 0
                    ? ("SCHED_FIFO " + std::to_string(r.fifo_priority) + ", memory locked").c_str()
                    : "default scheduler",
                r.seconds);
  return out + line;
}

void run_latency_command(const LatencyCli& cli) {
  LatencyOptions options = cli.options;
  options.low_latency = cli.profile == "low_latency";
  options.transports.clear();
  for (const std::string& name : cli.transports) {
    options.transports.push_back(parse_transport(name));
  }
  // SIGINT/SIGTERM end the run through the DDS destructors: no segments left in /dev/shm.
  options.stop = &stop_requested();
  if (options.samples < kSamplesForP9999) {
    std::fprintf(stderr, "edgestamp: warning: p99.99 needs at least %zu samples\n",
                 kSamplesForP9999);
  }
  if (options.rate_hz > 0.0) {
    const double paths = 2.0 + (options.zero_copy ? 1.0 : 0.0) + (options.low_latency ? 2.0 : 0.0);
    const double seconds = paths * static_cast<double>(options.repeat) *
                           static_cast<double>(options.warmup + options.samples) *
                           static_cast<double>(options.transports.size()) / options.rate_hz;
    std::fprintf(stderr, "edgestamp: latency: about %.0f s at %.0f Hz\n", seconds, options.rate_hz);
  }
  if (cli.fifo > 0) make_real_time(cli.fifo);
  LatencyReport report = run_latency(options);
  report.fifo_priority = cli.fifo;
  std::printf("%s", format_table(report).c_str());
  std::size_t lost = 0;
  for (const LatencyStats& s : report.rows) lost += s.lost;
  if (lost > 0) {
    std::fprintf(stderr, "edgestamp: warning: %zu samples lost (no estimate within %.3g s)\n", lost,
                 report.timeout_s);
  }
  if (!cli.json.empty()) {
    std::ofstream out(cli.json);
    out << latency_json(report);
    if (!out) throw Error(cli.json + ": cannot write the JSON report");
  }
}

}  // namespace
}  // namespace edgestamp

void add_latency_command(CLI::App& app) {
  auto cli = std::make_shared<edgestamp::LatencyCli>();
  edgestamp::LatencyOptions& o = cli->options;
  CLI::App* c = app.add_subcommand(
      "latency", "End-to-end latency of the DDS pipeline against a raw Fast DDS relay");
  c->add_option("config", o.config, "YAML with card and estimators (default: examples/demo.yaml)");
  edgestamp::add_set_option(*c, o.overrides);
  c->add_option("--rate", o.rate_hz, "Batches per second; 0: ping-pong (default 1000)")
      ->check(edgestamp::number_check(0.0, 1e6, false, false));
  c->add_option("--samples", o.samples, "Measured samples per path and transport (default 10000)")
      ->check(edgestamp::whole_number(1, 1e8));
  c->add_option("--warmup", o.warmup, "Discarded samples per path and transport (default 500)")
      ->check(edgestamp::whole_number(0, 1e8));
  c->add_option("--block", o.block, "Samples per block; raw and pipeline alternate (default 1000)")
      ->check(edgestamp::whole_number(1, 1e8));
  c->add_option("--repeat", o.repeat,
                "Run the whole alternation this many times; report each ratio's median and range "
                "(default 1)")
      ->check(edgestamp::whole_number(1, 1000));
  c->add_option("--timeout", o.timeout_s, "Seconds after which a sample is lost (default 0.5)")
      ->check(edgestamp::positive_seconds());
  c->add_option("--transport", cli->transports,
                "Comma-separated: intraprocess, shm, udp (default: all three)")
      ->delimiter(',')
      ->check(CLI::IsMember(edgestamp::command_line_transports()));
  c->add_option("--domain", o.domain_id, "DDS domain id (default: from the process id)")
      ->check(edgestamp::domain_id_check());
  c->add_option("--plugin", o.plugin, "Estimator plugin (overrides the config)");
  c->add_flag("--zero-copy", o.zero_copy,
              "Also run the pipeline on data-sharing with loaned samples (pipeline-zero-copy), "
              "against the same raw relay with the default QoS");
  c->add_option("--profile", cli->profile,
                "low_latency: also run the pipeline with dds.profile: low_latency (best-effort, "
                "data-sharing with loans, a waitset thread) beside a raw relay with the same QoS "
                "(default: default)")
      ->check(CLI::IsMember({"default", "low_latency"}));
  edgestamp::add_fifo_option(*c, cli->fifo, "every thread");
  c->add_option("--json", cli->json, "Also write the results as JSON to this file");
  c->callback([cli] { edgestamp::run_latency_command(*cli); });
}
