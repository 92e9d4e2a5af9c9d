#include "edgestamp/benchmarks/scale_bench.hpp"

#include <pthread.h>
#include <time.h>
#include <unistd.h>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "edgestamp/benchmarks/demo_config.hpp"
#include "edgestamp/benchmarks/latency_bench.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "scale_meters.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

namespace {

using Clock = std::chrono::steady_clock;
using scale_meters::Consumer;
using scale_meters::ConsumerResult;
using scale_meters::cpu_ns;
using scale_meters::HostMeter;
using scale_meters::HostResult;
using scale_meters::Window;

constexpr double kMatchTimeoutS = 10.0;
constexpr long long kUnknown = scale_meters::kUnknown;

double pct(long long part_ns, long long whole_ns) {
  if (part_ns < 0 || whole_ns <= 0) return std::numeric_limits<double>::quiet_NaN();
  return 100.0 * static_cast<double>(part_ns) / static_cast<double>(whole_ns);
}

Distribution distribution(const TimeHistogram& h) {
  return {h.percentile_us(0.50), h.percentile_us(0.99), h.max_us(), h.mean_us()};
}

// Waits while `count()` is below `target` and still grows, at most `cap_s`: a backlog
// drains, a dead link gives up after half a second without progress.
template <typename Count>
void drain(Count count, std::uint64_t target, double cap_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(cap_s);
  auto progress = Clock::now();
  for (std::uint64_t seen = count(); seen < target && Clock::now() < until;) {
    if (Clock::now() - progress > std::chrono::milliseconds(500)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (const std::uint64_t now = count(); now != seen) {
      progress = Clock::now();
      seen = now;
    }
  }
}

// Sleeps in short steps, so that a stop request (or the card finishing) ends it promptly.
void sleep_until(Clock::time_point t, const std::atomic<bool>* stop) {
  for (auto now = Clock::now(); now < t && !(stop != nullptr && stop->load()); now = Clock::now()) {
    std::this_thread::sleep_for(std::min<Clock::duration>(t - now, std::chrono::milliseconds(20)));
  }
}

ScaleRun run_once(const ConfigNode& root, const std::shared_ptr<const PluginLibrary>& plugin,
                  double rate_hz, std::size_t axes, const ScaleOptions& o, int domain, int index) {
  YAML::Node yaml = with_yaml_value(root.yaml(), {"card", "rate_hz"}, YAML::Node(rate_hz));
  yaml = with_yaml_value(yaml, {"axes"}, YAML::Node(axes));
  // derived: the file's name and the command line's --set kept, for the messages.
  RuntimeConfig config = load_runtime_config(root.derived(yaml, ""));
  if (o.samples && *o.samples != config.dds.samples) {
    config.dds.samples = *o.samples;
    // What the profile gives the other layout: frames cannot be loaned (not plain types).
    if (config.dds.per_period() && config.dds.zero_copy) {
      if (config.dds.profile != DdsProfile::kLowLatency) {
        throw Error(config.file + ": dds.zero_copy: true needs samples per_axis, not --samples " +
                    "per_period");
      }
      config.dds.zero_copy = false;
    }
  }
  if (o.profile) {
    // The profile's QoS over the config's: from the default profile's (reliable, copies).
    config.dds.events.reliable = true;
    config.dds.estimates.reliable = true;
    config.dds.zero_copy = false;
    config.dds = with_profile(config.dds, *o.profile);
  }
  DdsSettings s = config.dds;
  s.domain_id = domain;
  s.transport = o.transport;
  s.profiles_file.clear();  // the benchmark defines the transports, not an XML profile
  // Topics of this process and run alone: runs and processes in one domain never mix.
  s.topic_prefix += "scale/" + std::to_string(::getpid()) + "/" + std::to_string(index) + "/";

  // Contexts first: they must outlive the listeners that use their entities.
  std::unique_ptr<DdsContext> consumer_dds;
  if (o.consumer)
    consumer_dds = std::make_unique<DdsContext>(s, "edgestamp_scale_consumer", rate_hz);
  DdsContext host_dds(s, "edgestamp_scale_host", rate_hz);
  DdsContext card_dds(s, "edgestamp_scale_card", rate_hz);
  std::unique_ptr<Consumer> consumer;
  if (o.consumer) consumer = std::make_unique<Consumer>(*consumer_dds);
  HostMeter host(config, plugin, host_dds);
  CardNode card(config, card_dds);
  // Every link matched both ways: a batch sent before its reader matched would be lost.
  if (!card.wait_for_readers(1, kMatchTimeoutS) ||
      !wait_for_matches(host.host().reader(), 1, kMatchTimeoutS) ||
      (consumer && (!wait_for_matches(host.host().writer(), 1, kMatchTimeoutS) ||
                    !wait_for_matches(consumer->reader(), 1, kMatchTimeoutS)))) {
    throw Error("scale: card, host and consumer did not match within 10 s over " +
                std::string(transport_name(o.transport)) + " on domain " + std::to_string(domain));
  }

  Window w;
  w.period_ns = std::llround(1e9 / rate_hz);
  w.first_seq = static_cast<std::uint64_t>(std::llround(o.warmup_s * rate_hz));
  w.end_seq = w.first_seq + static_cast<std::uint64_t>(std::llround(o.seconds * rate_hz));
  const auto from = Clock::now() + std::chrono::nanoseconds(std::llround(o.warmup_s * 1e9));
  const auto to = from + std::chrono::nanoseconds(std::llround(o.seconds * 1e9));
  host.start(w);
  if (consumer) consumer->start(w);

  std::atomic<bool> card_stop{false}, card_done{false}, release{false};
  CardNodeStats card_stats;
  std::exception_ptr card_error;
  std::thread card_thread([&] {
    try {
      if (o.card_cpu >= 0) {
        // The card is another node in a plant (often another machine): off the host's core.
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(static_cast<std::size_t>(o.card_cpu), &one);
        if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) != 0) {
          throw Error("scale: --card-cpu " + std::to_string(o.card_cpu) + ": refused");
        }
      }
      card_stats = card.run(card_stop, w.end_seq, true);
    } catch (...) {
      card_error = std::current_exception();
    }
    card_done = true;
    // Alive until its CPU clock has been read: the last period ends just as the window does.
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  clockid_t card_clock{};
  pthread_getcpuclockid(card_thread.native_handle(), &card_clock);
  sleep_until(from, o.stop);
  const long long t0 = steady_now_ns(), process0 = cpu_ns(CLOCK_PROCESS_CPUTIME_ID),
                  card0 = cpu_ns(card_clock), host0 = host.thread_cpu_ns(),
                  consumer0 = consumer ? consumer->thread_cpu_ns() : kUnknown;
  sleep_until(to, o.stop);
  const auto since = [](long long now, long long then) {
    return now == kUnknown || then == kUnknown ? kUnknown : now - then;
  };
  const long long wall = steady_now_ns() - t0,
                  process_cpu = cpu_ns(CLOCK_PROCESS_CPUTIME_ID) - process0,
                  card_cpu = cpu_ns(card_clock) - card0,
                  host_cpu = since(host.thread_cpu_ns(), host0),
                  consumer_cpu = consumer ? since(consumer->thread_cpu_ns(), consumer0) : kUnknown;
  // Bounded: a card that cannot keep its rate would run on for as long as it lags. 3 s
  // leaves room for its final wait for acknowledgments (2 s at most).
  sleep_until(to + std::chrono::seconds(3), &card_done);
  const bool card_finished = card_done;
  card_stop = true;
  release = true;
  card_thread.join();
  if (card_error) std::rethrow_exception(card_error);
  if (o.stop != nullptr && o.stop->load()) throw Error("scale: interrupted");

  // Let the host and the consumer finish what was sent before counting.
  drain([&] { return host.result().stats.batches; }, card_stats.batches, 5.0);
  if (consumer) {
    host.host().writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    const std::uint64_t written = host.result().stats.estimates;
    drain([&] { return consumer->result().received; }, written, 5.0);
  }

  const HostResult h = host.result();
  ScaleRun r;
  r.rate_hz = rate_hz;
  r.axes = axes;
  r.seconds = static_cast<double>(wall) / 1e9;
  r.batches = h.batches;
  r.estimates = h.estimates;
  r.written = h.stats.estimates;
  r.lost = h.stats.missing_batches;
  r.duplicates = h.stats.duplicates + h.stats.out_of_order;
  r.failures = card_stats.write_failures + h.stats.invalid_batches + h.stats.write_failures;
  r.card_periods = card_stats.periods;
  r.card_missed = card_stats.missed_periods;
  r.completed = card_finished && card_stats.periods == w.end_seq;
  r.host_misses = h.misses;
  r.process = distribution(h.process);
  r.host = distribution(h.host);
  r.done = distribution(h.done);
  r.deliver = distribution(h.deliver);
  r.cpu_pct = pct(process_cpu, wall);
  r.card_pct = pct(card_cpu, wall);
  r.host_pct = pct(host_cpu, wall);
  r.consumer_pct = pct(consumer_cpu, wall);
  r.take_pct = pct(h.take_ns, wall);
  r.process_pct = pct(h.process_ns, wall);
  r.write_pct = pct(h.write_ns, wall);
  r.with_consumer = consumer != nullptr;
  r.allowed_misses = o.allowed_misses;
  const ConsumerResult c = consumer ? consumer->result() : ConsumerResult{};  // NaN: none
  r.received = c.received;
  r.consumer_misses = c.misses;
  r.consumer = distribution(c.latency);
  return r;
}

}  // namespace

ScaleReport run_scale(const ScaleOptions& o) {
  const auto finite = [](double v) { return v >= 0.0 && std::isfinite(v); };
  bool ok = finite(o.seconds) && o.seconds > 0.0 && finite(o.warmup_s) && !o.rates_hz.empty() &&
            (o.find_max || !o.axes.empty());
  for (double rate : o.rates_hz) ok = ok && finite(rate) && rate > 0.0;
  ok = ok && finite(o.allowed_misses) && o.allowed_misses < 1.0;
  if (!ok) throw Error("scale: seconds and rates > 0, warm-up >= 0, misses in [0, 1), K given");
  if (o.transport != Transport::kSharedMemory && o.transport != Transport::kUdp) {
    throw Error("scale: the transport must be shm or udp (see ScaleOptions::transport)");
  }
  // rate_hz and axes are set per run (run_once).
  const ConfigNode root = benchmark_config(o.config, o.overrides);
  const RuntimeConfig probe = load_runtime_config(root);
  if (probe.estimators.empty()) throw Error(probe.file + ": estimators: list at least one");
  const bool per_period =
      o.samples ? *o.samples == SampleLayout::kPerPeriod : probe.dds.per_period();
  // Per axis each (axis, estimator) is an instance; per period a frame holds the axes.
  const std::size_t limit =
      per_period ? msg::MAX_FRAME_AXES : kScaleInstanceLimit / probe.estimators.size();
  for (std::size_t k : o.find_max ? std::vector<std::size_t>{o.find_from} : o.axes) {
    if (k == 0 || k > limit) {
      throw Error("scale: K = " + std::to_string(k) + " is outside 1.." + std::to_string(limit) +
                  (per_period ? " (axes per frame)"
                              : " (" + std::to_string(kScaleInstanceLimit) +
                                    " estimate instances per topic)"));
    }
  }
  const auto plugin = PluginLibrary::open(resolve_plugin_path(o.plugin, probe.plugin));
  ScaleReport report;
  report.estimators = probe.estimators.size();
  report.transport = transport_name(o.transport);
  report.samples = per_period ? "per_period" : "per_axis";
  report.profile = profile_name(o.profile ? *o.profile : probe.dds.profile);
  report.card_cpu = o.card_cpu;
  report.domain_id = o.domain_id >= 0 ? o.domain_id : default_latency_domain();
  report.consumer = o.consumer;
  report.seconds = o.seconds;
  report.warmup_s = o.warmup_s;
  report.allowed_misses = o.allowed_misses;
  const auto start = Clock::now();
  int index = 0;
  const auto run = [&](double rate, std::size_t k) {
    report.runs.push_back(run_once(root, plugin, rate, k, o, report.domain_id, index++));
    if (o.on_run) o.on_run(report.runs.back());
    return report.runs.back().passed();
  };
  for (double rate : o.rates_hz) {
    if (o.find_max) {
      const auto passes = [&](std::size_t k) { return run(rate, k); };
      report.searches.push_back(find_max_axes(rate, o.find_from, limit, passes));
    } else {
      for (std::size_t k : o.axes) run(rate, k);
    }
  }
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace edgestamp
