// The DDS nodes: `card`, `host`, `run` (both in one process), `echo` and `monitor`.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "node_reports.hpp"
#include "real_time.hpp"
#include "stop_signal.hpp"

namespace edgestamp {
namespace {

struct NodeOptions {
  std::string config;
  std::string plugin;
  double seconds = 0.0;  // not given: the card's duration (card, run) or until stopped (host, ...)
  bool monitor = false;
  std::uint32_t axis = 0;
  bool any_axis = true;
  std::string estimator;
  std::uint64_t count = 0;
  int domain_id = -1;
  std::string transport;
  int wait_for_readers = 0;                // 0: do not wait
  double wait_timeout_s = 30.0;            // --wait-timeout: the longest wait for those readers
  double teardown_s = kTeardownDeadlineS;  // --teardown-timeout
  int cpu = -1;                            // --cpu; < 0: not pinned
  int fifo = 0;                            // --fifo; 0: the default scheduler
  std::vector<std::string> overrides;      // --set
  std::string format = "table";            // echo, monitor: --format
  double stats_every_s = 0.0;              // host: --stats-every; 0: at exit only
};

RuntimeConfig load(const NodeOptions& options) {
  RuntimeConfig config =
      load_runtime_config(ConfigNode::load_file(options.config, options.overrides));
  if (options.domain_id >= 0) config.dds.domain_id = options.domain_id;
  if (!options.transport.empty()) config.dds.transport = parse_transport(options.transport);
  return config;
}

std::shared_ptr<const PluginLibrary> open_plugin(const NodeOptions& options,
                                                 const RuntimeConfig& config) {
  return PluginLibrary::open_shared(resolve_plugin_path(options.plugin, config.plugin));
}

// Which plugin made which estimator (a config may give an estimator its own `plugin:`).
void report_plugins(const RuntimeConfig& config, const PluginLibrary& plugin) {
  std::vector<const EstimatorConfig*> estimators;
  for (const EstimatorConfig& e : config.estimators) estimators.push_back(&e);
  for (const AxisEntry& axis : config.axes) {
    for (const EstimatorConfig& e : axis.estimators) estimators.push_back(&e);
  }
  for (const std::string& line : plugin_lines(estimators, plugin)) {
    std::fprintf(stderr, "host: plugin %s\n", line.c_str());
  }
}

std::uint64_t periods_of(const NodeOptions& options, const RuntimeConfig& config) {
  if (options.seconds <= 0.0) return 0;
  // A float-to-integer conversion out of range is undefined: checked first (rate_hz may be
  // anything positive).
  const double periods = options.seconds * config.rate_hz;
  if (!(periods < 9.0e18)) {
    throw Error("--seconds " + std::to_string(options.seconds) + ": too many periods at " +
                std::to_string(config.rate_hz) + " Hz");
  }
  return static_cast<std::uint64_t>(periods);
}

// --cpu and --fifo for `threads`: the card's publishing loop is the calling thread, applied
// once its participant exists; the host's estimators run on Fast DDS's listener threads,
// which inherit what the whole process gets before any participant exists.
void apply_real_time(const NodeOptions& options, Threads threads) {
  if (options.cpu >= 0) pin_to_cpu(options.cpu, threads);
  if (options.fifo > 0) make_real_time(options.fifo, threads);
}

// The learned tables, when the host stops: a failed save is the command's error (exit 2).
void save_learned_state(EstimatorHost& host) {
  const std::size_t saved = host.save_learned_state();
  if (saved > 0) std::fprintf(stderr, "host: %zu calibration tables saved\n", saved);
}

// An error of the last step of a node (a calibration table that cannot be saved) is reported
// now, before the teardown, which the deadline may cut short; main then exits 1 (a failure
// while the command ran), or 2 for any other Error.
template <typename Step>
void report_now(Step&& step) {
  try {
    step();
  } catch (const RuntimeFailure& e) {
    std::fprintf(stderr, "edgestamp: error: %s\n", e.what());
    throw ReportedRuntimeFailure();
  } catch (const Error& e) {
    std::fprintf(stderr, "edgestamp: error: %s\n", e.what());
    throw ReportedFailure();
  }
}

// --wait-for-readers: polled in short steps, so that a stop signal ends the wait at once; a
// wait that ends without them says how long it waited and what the limit was.
void wait_for_hosts(const CardNode& card, const NodeOptions& options,
                    const std::atomic<bool>& stop) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto waited_s = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  bool matched = false;
  while (!(matched = card.wait_for_readers(options.wait_for_readers, 0.05)) && !stop.load() &&
         waited_s() < options.wait_timeout_s) {
  }
  if (!matched) {
    std::fprintf(stderr,
                 "edgestamp: warning: fewer than %d readers matched in %.1f s (%s; "
                 "--wait-timeout %g s)\n",
                 options.wait_for_readers, waited_s(),
                 stop.load() ? "stopped by a signal" : "the limit", options.wait_timeout_s);
    return;
  }
  // The readers' side of discovery completes a moment after the writer's; samples sent
  // before it would be missed by a volatile reader.
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
}

void run_card(const NodeOptions& options) {
  const auto& stop = stop_requested();  // first: a signal during start-up stops cleanly too
  const RuntimeConfig config = load(options);
  DdsContext dds(config.dds, "edgestamp_card", config.rate_hz);
  CardNode card(config, dds);
  const TeardownDeadline deadline(options.teardown_s);  // after the entities: ends before them
  if (options.wait_for_readers > 0) wait_for_hosts(card, options, stop);
  apply_real_time(options, Threads::kCaller);
  const CardNodeStats stats = [&] {
    const StopDeadline bounded(options.teardown_s);  // a driver's read that never returns
    return card.run(stop, periods_of(options, config), true);
  }();
  report(stats, card);
}

// Until --seconds or a stop, with the host's statistics every --stats-every seconds (so a
// long-running host shows its counters without being stopped); the totals come at exit too.
void wait_reporting(const EstimatorHost& host, const NodeOptions& options) {
  if (options.stats_every_s <= 0.0) {
    wait_for_stop(options.seconds);
    return;
  }
  using clock = std::chrono::steady_clock;
  const auto& stop = stop_requested();
  const auto start = clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  double next = options.stats_every_s;
  while (!stop.load()) {
    const double now = elapsed();
    if (options.seconds > 0.0 && now >= options.seconds) return;
    if (now >= next) {
      report(host.stats());
      next += options.stats_every_s;
      continue;
    }
    const double until = options.seconds > 0.0 ? std::min(next, options.seconds) : next;
    wait_for_stop(std::max(until - now, 1e-3));  // wait_for_stop(<= 0) would wait for ever
  }
}

void run_host(const NodeOptions& options) {
  stop_requested();
  const RuntimeConfig config = load(options);
  const auto plugin = open_plugin(options, config);
  apply_real_time(options, Threads::kProcess);
  DdsContext dds(config.dds, "edgestamp_host", config.rate_hz);
  EstimatorHost host(config, plugin, dds);
  report_plugins(config, *plugin);
  const TeardownDeadline deadline(options.teardown_s);
  wait_reporting(host, options);
  host.flush(1.0);
  report(host.stats());
  report_plugins(config, *plugin);
  report_now([&] { save_learned_state(host); });
}

void print_table_every_second(EstimateMonitor& monitor, const std::atomic<bool>& done,
                              OutputFormat format = OutputFormat::kTable) {
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  bool header = true;
  for (;;) {
    next += std::chrono::seconds(1);
    while (!done.load() && std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (done.load()) return;
    const std::vector<MonitorRow> rows = monitor.take_window(1.0);
    const bool quiet =
        std::all_of(rows.begin(), rows.end(), [](const MonitorRow& r) { return r.rate_hz == 0.0; });
    if (rows.empty() || quiet) continue;  // nothing arrived this second
    const double t_s = std::chrono::duration<double>(next - start).count();
    std::fputs(format_monitor(rows, format, t_s, header).c_str(), stdout);
    header = false;
    std::fflush(stdout);
  }
}

void run_both(const NodeOptions& options) {
  stop_requested();
  const RuntimeConfig config = load(options);
  const auto plugin = open_plugin(options, config);
  apply_real_time(options, Threads::kProcess);
  DdsContext host_dds(config.dds, "edgestamp_host", config.rate_hz);
  EstimatorHost host(config, plugin, host_dds);
  report_plugins(config, *plugin);
  DdsContext card_dds(config.dds, "edgestamp_card", config.rate_hz);
  CardNode card(config, card_dds);
  std::unique_ptr<DdsContext> monitor_dds;
  std::unique_ptr<EstimateMonitor> monitor;
  if (options.monitor) {
    monitor_dds = std::make_unique<DdsContext>(config.dds, "edgestamp_monitor", config.rate_hz);
    monitor = std::make_unique<EstimateMonitor>(*monitor_dds, true);
  }
  const TeardownDeadline deadline(options.teardown_s);
  if (!card.wait_for_readers(1, 10.0) || !host.wait_for_writers(1, 10.0)) {
    std::fprintf(stderr, "edgestamp: warning: no host matched the events topic within 10 s\n");
  }
  if (monitor &&
      (!monitor->wait_for_writers(1, 10.0) || !host.wait_for_estimate_readers(1, 10.0))) {
    std::fprintf(stderr, "edgestamp: warning: the monitor matched no estimates within 10 s\n");
  }
  std::atomic<bool> done{false};
  std::thread printer;
  if (monitor) printer = std::thread([&] { print_table_every_second(*monitor, done); });
  const CardNodeStats card_stats = [&] {
    const StopDeadline bounded(options.teardown_s);  // a driver's read that never returns
    return card.run(stop_requested(), periods_of(options, config), true);
  }();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last estimates
  done = true;
  if (printer.joinable()) printer.join();
  report(card_stats, card);
  report(host.stats());
  report_plugins(config, *plugin);
  report_now([&] { save_learned_state(host); });
}

void run_echo(const NodeOptions& options) {
  stop_requested();
  DdsSettings settings;
  if (!options.config.empty()) settings = load(options).dds;
  if (options.domain_id >= 0) settings.domain_id = options.domain_id;
  DdsContext dds(settings, "edgestamp_echo", 1e3);
  const OutputFormat format = parse_output_format(options.format);
  std::atomic<std::uint64_t> printed{0};
  std::mutex print_mutex;
  EstimateMonitor monitor(dds, false, [&](const msg::Estimate& e) {
    if (!options.any_axis && e.axis() != options.axis) return;
    if (!options.estimator.empty() && options.estimator != e.estimator().data()) return;
    if (options.count != 0 && printed.load() >= options.count) return;
    std::lock_guard<std::mutex> lock(print_mutex);
    std::fputs(format_estimate(e, format, printed.load() == 0).c_str(), stdout);
    std::fflush(stdout);
    ++printed;
  });
  const TeardownDeadline deadline(options.teardown_s);
  const auto& stop = stop_requested();
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options.seconds);
  while (!stop.load() && (options.count == 0 || printed.load() < options.count) &&
         (options.seconds <= 0.0 || std::chrono::steady_clock::now() < until)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void run_monitor(const NodeOptions& options) {
  stop_requested();
  DdsSettings settings;
  if (!options.config.empty()) settings = load(options).dds;
  if (options.domain_id >= 0) settings.domain_id = options.domain_id;
  DdsContext dds(settings, "edgestamp_monitor", 1e3);
  EstimateMonitor monitor(dds, true);
  const TeardownDeadline deadline(options.teardown_s);
  std::atomic<bool> done{false};
  const OutputFormat format = parse_output_format(options.format);
  std::thread printer([&] { print_table_every_second(monitor, done, format); });
  wait_for_stop(options.seconds);
  done = true;
  printer.join();
}

CLI::App* node_command(CLI::App& app, const char* name, const char* help,
                       const std::shared_ptr<NodeOptions>& options, bool config_required) {
  CLI::App* command = app.add_subcommand(name, help);
  auto* config = command->add_option("config", options->config, "YAML configuration");
  if (config_required) config->required();
  add_set_option(*command, options->overrides);
  command->add_option("--domain", options->domain_id, "DDS domain id (overrides the config)")
      ->check(domain_id_check());
  command->add_option("--transport", options->transport, "shm, udp or intraprocess")
      ->check(CLI::IsMember(command_line_transports()));
  command
      ->add_option("--teardown-timeout", options->teardown_s,
                   "Seconds Fast DDS's teardown may take after the statistics; then the node "
                   "removes its shared memory and exits anyway (default 5)")
      ->check(positive_seconds());
  return command;
}

// What `host` and `run` share: the plugin, and the scheduling of the estimators' threads.
// They are the listener threads Fast DDS creates: only the whole process, set before any
// participant exists, reaches them.
void add_host_options(CLI::App& command, NodeOptions& options) {
  command.add_option("--plugin", options.plugin, "Estimator plugin (overrides the config)");
  add_real_time_options(
      command, options.cpu, options.fifo,
      "every thread, Fast DDS's listener threads (which run the estimators) included,");
}

}  // namespace
}  // namespace edgestamp

void add_node_commands(CLI::App& app) {
  using edgestamp::NodeOptions;
  auto card = std::make_shared<NodeOptions>();
  auto* c = edgestamp::node_command(app, "card", "Simulated counter card node", card, true);
  c->add_option("--seconds", card->seconds, "Run time (default: the card's duration_s)")
      ->check(edgestamp::positive_seconds());
  c->add_option("--wait-for-readers", card->wait_for_readers,
                "Start publishing once this many hosts subscribe, waiting at most --wait-timeout "
                "(default 0: do not wait)")
      ->check(edgestamp::whole_number(0, 1000));
  c->add_option("--wait-timeout", card->wait_timeout_s,
                "The longest wait of --wait-for-readers, in seconds (default 30)")
      ->check(edgestamp::positive_seconds());
  // The card's real-time thread is its publishing loop; Fast DDS's own threads stay as they are.
  edgestamp::add_real_time_options(*c, card->cpu, card->fifo,
                                   "the card's publishing thread (not Fast DDS's)");
  c->callback([card] { edgestamp::run_card(*card); });

  auto host = std::make_shared<NodeOptions>();
  auto* h = edgestamp::node_command(app, "host", "Estimator host node", host, true);
  h->add_option("--seconds", host->seconds, "Run time (default: until SIGINT/SIGTERM/SIGHUP)")
      ->check(edgestamp::positive_seconds());
  edgestamp::add_host_options(*h, *host);
  h->add_option("--stats-every", host->stats_every_s,
                "Print the statistics every S seconds as well as at exit (default: at exit)")
      ->check(edgestamp::positive_seconds());
  h->callback([host] { edgestamp::run_host(*host); });

  auto run = std::make_shared<NodeOptions>();
  auto* r = edgestamp::node_command(app, "run", "Card and host in one process", run, true);
  r->add_option("--seconds", run->seconds, "Run time (default: the card's duration_s)")
      ->check(edgestamp::positive_seconds());
  edgestamp::add_host_options(*r, *run);
  r->add_flag("--monitor", run->monitor, "Print the monitor table every second");
  r->callback([run] { edgestamp::run_both(*run); });

  auto echo = std::make_shared<NodeOptions>();
  auto* e = edgestamp::node_command(app, "echo", "Print estimates as they arrive", echo, false);
  e->add_option("--axis", echo->axis, "Only this axis")
      ->check(edgestamp::whole_number(0, 4294967295.0))
      ->each([echo](const std::string&) { echo->any_axis = false; });
  e->add_option("--estimator", echo->estimator, "Only this estimator");
  e->add_option("--count", echo->count, "Exit after this many estimates")
      ->check(edgestamp::whole_number(1, 9007199254740992.0));  // 2^53: exact as a double
  e->add_option("--seconds", echo->seconds, "Exit after this time")
      ->check(edgestamp::positive_seconds());
  e->add_option("--format", echo->format, "table (default), csv or json (one object a line)")
      ->check(CLI::IsMember(edgestamp::output_format_names()));
  e->callback([echo] { edgestamp::run_echo(*echo); });

  auto monitor = std::make_shared<NodeOptions>();
  auto* m =
      edgestamp::node_command(app, "monitor", "Live table of estimate quality", monitor, false);
  m->add_option("--seconds", monitor->seconds, "Exit after this time")
      ->check(edgestamp::positive_seconds());
  m->add_option("--format", monitor->format, "table (default), csv or json (one object a line)")
      ->check(CLI::IsMember(edgestamp::output_format_names()));
  m->callback([monitor] { edgestamp::run_monitor(*monitor); });
}
