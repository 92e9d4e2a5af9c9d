// `edgestamp scale [CONFIG]`: how many axes one host process carries at each rate, with the
// per-batch time distribution and where the CPU time goes (see
// benchmarks/include/edgestamp/benchmarks/scale_bench.hpp).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/benchmarks/scale_bench.hpp"
#include "edgestamp/core/error.hpp"
#include "real_time.hpp"
#include "stop_signal.hpp"

namespace edgestamp {
namespace {

struct ScaleCli {
  ScaleOptions options;
  std::string transport = "shm";
  std::string samples;  // empty: the config's dds.samples
  std::string profile;  // empty: the config's dds.profile and QoS
  bool no_consumer = false;
  int cpu = -1;
  int fifo = 0;  // SCHED_FIFO priority; 0: the default scheduler
  std::string json;
};

std::string num(double value, const char* format = "%.1f") {
  if (!std::isfinite(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// Everything but the threads measured: Fast DDS's event, discovery and other receive threads.
double other_pct(const ScaleRun& r) {
  return r.cpu_pct - r.card_pct - r.host_pct - (r.with_consumer ? r.consumer_pct : 0.0);
}

std::string format_tables(const ScaleReport& report) {
  std::string out;
  char line[320];
  std::snprintf(
      line, sizeof line,
      "scale: K axes x %zu estimators, card + host%s in one process, %s, samples %s, profile "
      "%s, %s; %.3g s measured after %.3g s warm-up per run\n",
      report.estimators, report.consumer ? " + consumer" : "", report.transport.c_str(),
      report.samples.c_str(), report.profile.c_str(),
      ((report.cpu >= 0 ? "pinned to cpu " + std::to_string(report.cpu) : "not pinned") +
       (report.card_cpu >= 0 ? ", card thread on cpu " + std::to_string(report.card_cpu) : "") +
       (report.fifo_priority > 0 ? ", SCHED_FIFO " + std::to_string(report.fifo_priority) : ""))
          .c_str(),
      report.seconds, report.warmup_s);
  out += line;
  out +=
      "host_miss: batches whose last estimate was written > 1 period after the batch's publish "
      "stamp; ctl_miss / ctl_lost: estimates the consumer took > 1 period after it / never.\n"
      "CPU: % of one core over the window; take/proc/write: the host thread's wall time; "
      "us/axis: host and Fast DDS CPU (all but card and consumer) per axis and period\n";
  std::snprintf(
      line, sizeof line,
      "%7s %5s %9s %10s %4s %4s %4s %9s %9s %8s %8s %6s %6s %6s %6s %6s %6s %6s %6s %7s  %s\n",
      "rate_Hz", "K", "batches", "estimates", "lost", "dup", "fail", "card_miss", "host_miss",
      "ctl_miss", "ctl_lost", "cpu%", "card%", "host%", "ctl%", "other%", "take%", "proc%",
      "write%", "us/axis", "result");
  out += line;
  for (const ScaleRun& r : report.runs) {
    std::snprintf(
        line, sizeof line,
        "%7.0f %5zu %9llu %10llu %4llu %4llu %4llu %9llu %9llu %8s %8s %6s %6s %6s %6s %6s "
        "%6s %6s %6s %7s  %s\n",
        r.rate_hz, r.axes, static_cast<unsigned long long>(r.batches),
        static_cast<unsigned long long>(r.estimates), static_cast<unsigned long long>(r.lost),
        static_cast<unsigned long long>(r.duplicates), static_cast<unsigned long long>(r.failures),
        static_cast<unsigned long long>(r.card_missed),
        static_cast<unsigned long long>(r.host_misses),
        r.with_consumer ? std::to_string(r.consumer_misses).c_str() : "-",
        r.with_consumer ? std::to_string(r.written - std::min(r.received, r.written)).c_str() : "-",
        num(r.cpu_pct).c_str(), num(r.card_pct).c_str(), num(r.host_pct).c_str(),
        num(r.with_consumer ? r.consumer_pct : NAN).c_str(), num(other_pct(r)).c_str(),
        num(r.take_pct).c_str(), num(r.process_pct).c_str(), num(r.write_pct).c_str(),
        num(r.host_us_per_axis_period(), "%.2f").c_str(),
        r.passed()    ? "pass"
        : r.completed ? "FAIL"
                      : "FAIL (card behind)");
    out += line;
  }
  out += "\nper-batch times [us], p50 / p99 / max\n";
  std::snprintf(line, sizeof line, "%7s %5s  %-22s %-22s %-22s %-22s %-22s\n", "rate_Hz", "K",
                "process", "host take->done", "publish->take", "publish->done",
                "publish->ctl (each)");
  out += line;
  const auto triple = [](const Distribution& d) {
    return num(d.p50_us) + " / " + num(d.p99_us) + " / " + num(d.max_us, "%.0f");
  };
  for (const ScaleRun& r : report.runs) {
    std::snprintf(line, sizeof line, "%7.0f %5zu  %-22s %-22s %-22s %-22s %-22s\n", r.rate_hz,
                  r.axes, triple(r.process).c_str(), triple(r.host).c_str(),
                  triple(r.deliver).c_str(), triple(r.done).c_str(), triple(r.consumer).c_str());
    out += line;
  }
  std::snprintf(line, sizeof line,
                "pass: no batch lost, repeated or refused; host_miss and card_miss at most %g of "
                "batches and periods\n",
                report.allowed_misses);
  out += line;
  for (const ScaleSearch& s : report.searches) {
    std::snprintf(
        line, sizeof line, "largest K that passed at %.0f Hz: %zu%s\n", s.rate_hz, s.largest_passed,
        s.smallest_failed == 0 ? " (the limit; none failed)"
                               : (" (" + std::to_string(s.smallest_failed) + " failed)").c_str());
    out += line;
  }
  std::snprintf(line, sizeof line, "domain %d, run time %.1f s\n", report.domain_id, report.wall_s);
  return out + line;
}

void run_scale_command(const ScaleCli& cli) {
  ScaleOptions options = cli.options;
  options.transport = parse_transport(cli.transport);
  options.consumer = !cli.no_consumer;
  if (!cli.samples.empty()) {
    options.samples =
        cli.samples == "per_period" ? SampleLayout::kPerPeriod : SampleLayout::kPerAxis;
  }
  if (!cli.profile.empty()) {
    options.profile = cli.profile == "low_latency" ? DdsProfile::kLowLatency : DdsProfile::kDefault;
  }
  // SIGINT/SIGTERM end the run through the DDS destructors: no segments left in /dev/shm.
  options.stop = &stop_requested();
  options.on_run = [](const ScaleRun& r) {
    std::fprintf(stderr, "edgestamp: scale: %.0f Hz, K = %zu: %s (host p99 %s us, cpu %s %%)\n",
                 r.rate_hz, r.axes, r.passed() ? "pass" : "FAIL", num(r.host.p99_us).c_str(),
                 num(r.cpu_pct).c_str());
  };
  if (cli.cpu >= 0) pin_to_cpu(cli.cpu);
  if (cli.fifo > 0) make_real_time(cli.fifo);
  ScaleReport report = run_scale(options);
  report.cpu = cli.cpu;
  report.fifo_priority = cli.fifo;
  std::printf("%s", format_tables(report).c_str());
  if (!cli.json.empty()) {
    std::ofstream out(cli.json);
    out << scale_json(report);
    if (!out) throw Error(cli.json + ": cannot write the JSON report");
  }
}

}  // namespace
}  // namespace edgestamp

void add_scale_command(CLI::App& app) {
  auto cli = std::make_shared<edgestamp::ScaleCli>();
  edgestamp::ScaleOptions& o = cli->options;
  CLI::App* c = app.add_subcommand(
      "scale", "How many axes one host process carries: K axes x estimators, paced card");
  c->add_option("config", o.config, "YAML with card and estimators (default: the demo config)");
  edgestamp::add_set_option(*c, o.overrides);
  c->add_option("--rate", o.rates_hz, "Comma-separated rates in Hz (default 1000,4000)")
      ->delimiter(',')
      ->check(edgestamp::number_check(0.0, 1e6, true, false));
  c->add_option("--axes", o.axes, "Comma-separated K per rate (default 16,64,256)")
      ->delimiter(',')
      ->check(edgestamp::whole_number(1, 4096));
  c->add_option("--seconds", o.seconds, "Measured seconds per run (default 30)")
      ->check(edgestamp::positive_seconds());
  c->add_option("--warmup", o.warmup_s, "Discarded seconds before each run (default 1)")
      ->check(edgestamp::number_check(0.0, edgestamp::kMaxSeconds, false, false));
  c->add_flag("--find-max", o.find_max,
              "Per rate: double K from --from until a run misses; report the largest that passed");
  c->add_option("--from", o.find_from, "First K of --find-max (default 16)")
      ->check(edgestamp::whole_number(1, 4096));
  c->add_option("--allow-miss", o.allowed_misses,
                "Fraction of deadlines and card periods a passing run may miss (default 0)")
      ->check(edgestamp::number_check(0.0, 0.999, false, false));
  c->add_option("--samples", cli->samples,
                "per_axis or per_period: one sample per axis or per card and period (default: "
                "the config's dds.samples, per_axis)")
      ->check(CLI::IsMember({"per_axis", "per_period"}));
  c->add_option("--profile", cli->profile,
                "default or low_latency: that dds.profile's QoS over the config's (default: the "
                "config's)")
      ->check(CLI::IsMember({"default", "low_latency"}));
  c->add_option("--transport", cli->transport, "shm (default) or udp")
      ->check(CLI::IsMember(edgestamp::transport_names(
          {edgestamp::Transport::kSharedMemory, edgestamp::Transport::kUdp})));
  c->add_flag("--no-consumer", cli->no_consumer,
              "No reader of the estimates (their writes then go nowhere)");
  edgestamp::add_cpu_option(*c, cli->cpu, "the whole process");
  c->add_option("--card-cpu", o.card_cpu,
                "Move the card's publishing thread to this core (a card is another node)")
      ->check(edgestamp::whole_number(0, 4095));
  edgestamp::add_fifo_option(*c, cli->fifo, "every thread");
  c->add_option("--domain", o.domain_id, "DDS domain id (default: from the process id)")
      ->check(edgestamp::domain_id_check());
  c->add_option("--plugin", o.plugin, "Estimator plugin (overrides the config)");
  c->add_option("--json", cli->json, "Also write the results as JSON to this file");
  c->callback([cli] { edgestamp::run_scale_command(*cli); });
}
