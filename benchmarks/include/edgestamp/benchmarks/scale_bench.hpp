// `edgestamp scale`: how many axes one host process carries. A paced card node publishes K
// axes' batches per period; a host runs the estimators (the embedded demo config: naive,
// σ = 0, σ = 3) on every batch and publishes 3K estimates; a consumer (the controller's
// stand-in) takes them. All three are participants of this one process, so one steady clock
// times every hand-off, and pinning the process (`edgestamp scale --cpu N`) puts the whole
// system on one core.
//
// The host is the product's EstimatorHost, timed through its HostProbe: steady-clock stamps
// around each sample's take, processing (AxisPipeline: checks, decoding, estimators) and
// estimate writes, so that a batch's time splits into DDS delivery (publish -> take),
// estimation and writes, and the host thread's CPU time can be read. Both sample layouts
// (dds.samples: per_axis, per_period) and loaned samples are measured as they run.
//
// What limits K is measured, not assumed: per run the CPU time of the card's thread (K batch
// and K truth writes per period), of the host's receive thread (K takes and process calls,
// 3K writes) with its wall time split into take / process / write, of the consumer's thread
// (3K takes) and of the whole process (the rest: Fast DDS's event and discovery threads).
//
// What limits K, per layout, is in docs/benchmarks.md ("Scale").
#pragma once

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/config/dds_settings.hpp"
#include "edgestamp/core/percentile.hpp"

namespace edgestamp {

// Durations in ns in log-linear buckets (64 per power of two: < 1.6 % relative error): a
// 30 s run at 4 kHz x 1024 axes is 123 M batches, too many to keep as samples, and adding
// one allocates nothing.
class TimeHistogram {
 public:
  void add(long long ns) {
    const auto v = static_cast<std::uint64_t>(std::max(ns, 0LL));
    ++buckets_[bucket(v)];
    ++count_;
    max_ns_ = std::max(max_ns_, v);
    sum_ns_ += static_cast<double>(v);
  }
  std::uint64_t count() const { return count_; }
  // The nearest-rank percentile of edgestamp/core/percentile.hpp, approximated: the upper
  // end of the bucket holding the sample of that rank, capped at the exact maximum. Never
  // below the exact value and less than 1/64 (1.6 %) above it; exact below 64 ns. NaN if empty.
  double percentile_us(double p) const {
    const std::uint64_t rank = percentile_rank(count_, p);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < buckets_.size() && count_ > 0; ++i) {
      if ((seen += buckets_[i]) >= rank)
        return std::min(upper(i), static_cast<double>(max_ns_)) / 1e3;
    }
    return max_us();
  }
  double max_us() const { return count_ == 0 ? nan() : static_cast<double>(max_ns_) / 1e3; }
  double mean_us() const {
    return count_ == 0 ? nan() : sum_ns_ / static_cast<double>(count_) / 1e3;
  }

 private:
  static constexpr std::size_t kSub = 64;
  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }
  static std::size_t bucket(std::uint64_t v) {
    if (v < kSub) return v;
    const int e = static_cast<int>(std::bit_width(v)) - 1;  // >= 6
    return kSub * static_cast<std::size_t>(e - 5) + ((v >> (e - 6)) - kSub);
  }
  static double upper(std::size_t i) {
    if (i < kSub) return static_cast<double>(i);
    return std::ldexp(static_cast<double>(i % kSub + kSub + 1), static_cast<int>(i / kSub) - 1) -
           1.0;
  }
  std::vector<std::uint64_t> buckets_ = std::vector<std::uint64_t>(kSub * 59, 0);
  std::uint64_t count_ = 0;
  std::uint64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

// Percentiles of one per-batch duration, microseconds; NaN where not measured.
struct Distribution {
  double p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
};

struct ScaleRun {
  double rate_hz = 0.0;
  std::size_t axes = 0;
  double seconds = 0.0;                             // measured window
  std::uint64_t batches = 0;                        // taken by the host in the window
  std::uint64_t estimates = 0;                      // written for those batches
  std::uint64_t written = 0;                        // estimates the host wrote, whole run
  std::uint64_t received = 0;                       // estimates the consumer took, whole run
  std::uint64_t lost = 0;                           // batch sequence numbers the host never saw
  std::uint64_t duplicates = 0;                     // batches seen twice or out of order
  std::uint64_t failures = 0;                       // refused writes, invalid or unknown samples
  std::uint64_t card_periods = 0, card_missed = 0;  // whole run: the card's own pacing
  // Deadline misses: batches whose estimate set was complete more than one period after the
  // batch's publish stamp at the host (its last write returned): the criterion. At the
  // consumer, estimates taken more than one period after it (informative).
  std::uint64_t host_misses = 0;
  std::uint64_t consumer_misses = 0;
  Distribution process;   // AxisPipeline::process
  Distribution host;      // host take -> last estimate written: process + 3 writes
  Distribution done;      // publish -> last estimate written by the host
  Distribution deliver;   // publish -> host take: DDS delivery, queueing behind other axes
  Distribution consumer;  // publish -> each estimate taken by the consumer
  // CPU time over the window as % of one core: whole process, card, host, consumer thread
  // (intraprocess: the host and consumer run inside the writers' calls, so in the card's).
  double cpu_pct = 0, card_pct = 0, host_pct = 0, consumer_pct = 0;
  // The host's wall time in take / process / write of the measured batches, % of the window.
  double take_pct = 0, process_pct = 0, write_pct = 0;
  bool with_consumer = false;
  bool completed = true;  // false: the card fell behind past the bound or ran out

  double allowed_misses = 0.0;  // ScaleOptions::allowed_misses of the run

  // The criterion and then some: no deadline missed at the host, no card period
  // missed (or at most the allowed fraction), no batch lost, repeated or refused, every
  // period run. The consumer only times delivery: what it misses (best-effort estimates
  // may be dropped) is reported as written - received, not judged.
  // The host's CPU and Fast DDS's (every thread but the card's and the consumer's), per axis
  // and controller period, in microseconds: what one more axis costs the host's machine.
  double host_us_per_axis_period() const {
    const double pct = cpu_pct - card_pct - (with_consumer ? consumer_pct : 0.0);
    return pct / 100.0 * 1e6 / (rate_hz * static_cast<double>(axes));
  }

  bool passed() const {
    const auto within = [this](std::uint64_t misses, std::uint64_t of) {
      return static_cast<double>(misses) <= allowed_misses * static_cast<double>(of);
    };
    return completed && within(host_misses, batches) && within(card_missed, card_periods) &&
           lost == 0 && duplicates == 0 && failures == 0;
  }
};

struct ScaleSearch {
  double rate_hz = 0.0;
  std::size_t largest_passed = 0;   // 0: none
  std::size_t smallest_failed = 0;  // 0: none up to the limit
};

// Each (axis, estimator) is a keyed instance; Fast DDS's per-topic limit (kMaxInstances in
// dds_context.cpp) caps K at this / estimators.
constexpr std::size_t kScaleInstanceLimit = 4096;

struct ScaleOptions {
  std::string config;  // YAML with card and estimators; empty: the embedded demo config
  std::vector<std::string> overrides;  // --set KEY.PATH=VALUE, applied to the config
  std::string plugin;                  // empty: the config's, else next to the binary
  std::vector<double> rates_hz{1000.0, 4000.0};
  std::vector<std::size_t> axes{16, 64, 256};  // K per run (ignored by find_max)
  double seconds = 30.0;                       // measured per run
  double warmup_s = 1.0;                       // per run, before the measurement: discarded
  bool find_max = false;                       // per rate: see find_max_axes
  std::size_t find_from = 16;
  // Fraction of batches (host deadlines) and periods (card) a passing run may miss. 0, the
  // issue's criterion, measures jitter as much as capacity: on a shared VM a single late
  // wake-up in 30 s fails a run at any K; a small fraction finds the throughput limit.
  double allowed_misses = 0.0;
  // shm or udp. Not intraprocess: Fast DDS 2.9 deadlocked deleting this benchmark's
  // participants (a WLP liveliness assertion delivered intraprocess during teardown).
  Transport transport = Transport::kSharedMemory;
  std::optional<SampleLayout> samples;  // set: instead of the config's dds.samples
  // set: this profile's QoS (with_profile) over the config's, explicit keys included, as
  // `edgestamp latency --profile` measures it
  std::optional<DdsProfile> profile;
  int card_cpu = -1;     // >= 0: the card's publishing thread on this core (the rest elsewhere)
  bool consumer = true;  // a reader of the estimates, as a controller would be
  int domain_id = -1;    // < 0: default_latency_domain()
  const std::atomic<bool>* stop = nullptr;      // set: abandon the run (throws Error)
  std::function<void(const ScaleRun&)> on_run;  // after every run (progress); may be empty
};

struct ScaleReport {
  std::vector<ScaleRun> runs;
  std::vector<ScaleSearch> searches;  // find_max only
  std::size_t estimators = 0;
  std::string transport;
  std::string samples;  // dds.samples of the runs
  std::string profile;  // dds.profile of the runs
  int domain_id = 0;
  int cpu = -1;           // the core the caller pinned the process to; < 0: not pinned
  int card_cpu = -1;      // ScaleOptions::card_cpu
  int fifo_priority = 0;  // SCHED_FIFO priority the caller ran it at; 0: default scheduler
  bool consumer = true;
  double seconds = 0.0, warmup_s = 0.0, allowed_misses = 0.0;
  double wall_s = 0.0;  // the whole command
};

// --find-max at one rate: K doubles from `from` while runs pass (up to `limit`); when `from`
// already fails, K halves until one passes. The largest K lies below smallest_failed.
template <typename Run>
ScaleSearch find_max_axes(double rate_hz, std::size_t from, std::size_t limit, Run passes) {
  ScaleSearch s{rate_hz, 0, 0};
  for (std::size_t k = from; k <= limit; k *= 2) {
    if (!passes(k)) {
      s.smallest_failed = k;
      break;
    }
    s.largest_passed = k;
  }
  for (std::size_t k = from / 2; s.largest_passed == 0 && k >= 1; k /= 2) {
    (passes(k) ? s.largest_passed : s.smallest_failed) = k;
  }
  return s;
}

// Every rate x K of `options` (or the search per rate). Throws Error for a bad configuration,
// a match that never happens or a stop request.
ScaleReport run_scale(const ScaleOptions& options);

// The report as JSON (nlohmann::json, so every number reads back as written): the run's
// settings, one object per run with its distributions, the searches; null where a meter
// did not run (JSON has no NaN).
std::string scale_json(const ScaleReport& report);

}  // namespace edgestamp
