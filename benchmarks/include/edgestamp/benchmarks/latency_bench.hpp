// `edgestamp latency`: end-to-end latency of the DDS pipeline (card publishes a batch, the
// host decodes and estimates and publishes the estimates, a subscriber receives them) next
// to a raw Fast DDS relay with the same payloads, QoS and transport, measured in the same run;
// optionally also the pipeline with data-sharing and loaned samples (dds.zero_copy).
// All roles are participants of this one process, so one steady clock times both ends.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "edgestamp/config/dds_settings.hpp"

namespace edgestamp {

struct LatencyOptions {
  std::string config;  // YAML with card and estimators; empty: the embedded demo config
  std::vector<std::string> overrides;  // --set KEY.PATH=VALUE, applied to the config
  std::string plugin;                  // empty: the config's, else next to the binary
  std::vector<Transport> transports{Transport::kIntraprocess, Transport::kSharedMemory,
                                    Transport::kUdp};
  double rate_hz = 1000.0;      // batches per second; 0: ping-pong (next batch on arrival)
  std::size_t warmup = 500;     // per path and transport, discarded
  std::size_t samples = 10000;  // measured per path and transport
  std::size_t block = 1000;     // samples per block; the paths alternate block by block
  double timeout_s = 0.5;       // per sample: later (or never) is lost
  int domain_id = -1;           // < 0: default_latency_domain()
  // Also run "pipeline-zero-copy": the pipeline with dds.zero_copy (data-sharing, loans),
  // against the same raw relay with the default QoS. raw and pipeline never use it.
  bool zero_copy = false;
  // Also run "low_latency": the pipeline with dds.profile: low_latency (best-effort,
  // data-sharing with loans, a waitset thread), beside "raw-low_latency", the raw relay with
  // the same QoS, loans and wake-up. Its ratios are to both raw relays.
  bool low_latency = false;
  // The whole alternation (warm-up and measured blocks of every path) this many times per
  // transport, on the same participants: the spread of the ratios over the repeats says how
  // far one run's ratio can be trusted on this machine.
  std::size_t repeat = 1;
  const std::atomic<bool>* stop = nullptr;  // set: abandon the run (throws Error)
};

// One row of the table: latency of one path over one transport, in microseconds.
struct LatencyStats {
  std::string path;         // "raw", "pipeline" or "pipeline-zero-copy"
  std::string transport;    // "intraprocess", "shm", "udp"
  std::size_t samples = 0;  // received within the timeout
  std::size_t lost = 0;     // not received within the timeout (samples + lost = requested)
  double stdev_us = 0, mean_us = 0, min_us = 0, p50_us = 0, p90_us = 0, p99_us = 0, p9999_us = 0,
         max_us = 0;       // NaN when no sample arrived
  double host_p50_us = 0;  // median host_processing_ns of the measured estimate
  // p99 of each measured block, in run order (NaN for a block that received nothing). The
  // paths alternate block by block, so block b of two paths saw the same stretch of machine.
  std::vector<double> block_p99_us;
};

struct LatencyReport {
  // Per transport: raw, pipeline[, pipeline-zero-copy], over the samples of every repeat.
  std::vector<LatencyStats> rows;
  // The same rows for each repeat alone (repeats[r][i] is rows[i]'s path in repeat r).
  std::vector<std::vector<LatencyStats>> repeats;
  std::size_t estimates_per_batch = 0;  // the pipeline's estimators = the relay's replies
  int domain_id = 0;
  double rate_hz = 0.0;
  std::size_t warmup = 0, samples = 0, block = 0, repeat = 1;
  double timeout_s = 0.0;
  double seconds = 0.0;   // wall time of the whole run
  std::string order;      // how the paths alternated
  int fifo_priority = 0;  // SCHED_FIFO priority the caller ran it at; 0: default scheduler
};

// Runs every transport of `options` in turn, raw and pipeline alternating in blocks.
// Throws Error for a bad configuration, a match that never happens or a stop request.
LatencyReport run_latency(const LatencyOptions& options);

// Statistics of one path; `latency_us` holds the received samples only.
LatencyStats latency_stats(std::string path, std::string transport, std::vector<double> latency_us,
                           std::size_t lost, std::vector<double> host_us);

// path / baseline per transport, the figure that matters (NaN where a path got nothing).
// Every path is compared with "raw" (the default reliable relay); a path P whose own relay
// "raw-P" ran (low_latency) is compared with that one too.
struct LatencyRatio {
  std::string path;  // "pipeline", "pipeline-zero-copy", "low_latency"
  std::string transport;
  double p50 = 0.0;
  double p99 = 0.0;
  // Median over block pairs of path p99 / raw p99 of the same block: on a machine whose
  // stalls come and go (a VM), one stall lands in one path's pooled p99; this ratio is
  // robust to it. NaN when no pair has both.
  double p99_block_median = 0.0;
  std::string baseline = "raw";  // "raw" or "raw-<path>"
};

// A domain id of this process's own in 1..232 (Fast DDS keeps every derived port valid).
int default_latency_domain();

// Reading a report needs no DDS: the ratios are header-only.

inline bool is_raw_path(const std::string& path) { return path.rfind("raw", 0) == 0; }

inline std::vector<LatencyRatio> latency_ratios(const std::vector<LatencyStats>& rows) {
  std::vector<LatencyRatio> ratios;
  for (const LatencyStats& raw : rows) {
    if (!is_raw_path(raw.path)) continue;
    for (const LatencyStats& s : rows) {
      if (is_raw_path(s.path) || s.transport != raw.transport) continue;
      if (raw.path != "raw" && raw.path != "raw-" + s.path) continue;
      std::vector<double> pairs;
      for (std::size_t b = 0; b < std::min(s.block_p99_us.size(), raw.block_p99_us.size()); ++b) {
        const double ratio = s.block_p99_us[b] / raw.block_p99_us[b];
        if (std::isfinite(ratio)) pairs.push_back(ratio);
      }
      double median = std::numeric_limits<double>::quiet_NaN();
      if (!pairs.empty()) {
        std::sort(pairs.begin(), pairs.end());
        const std::size_t h = pairs.size() / 2;
        median = pairs.size() % 2 == 1 ? pairs[h] : 0.5 * (pairs[h - 1] + pairs[h]);
      }
      ratios.push_back(
          {s.path, raw.transport, s.p50_us / raw.p50_us, s.p99_us / raw.p99_us, median, raw.path});
    }
  }
  return ratios;
}

inline std::vector<LatencyRatio> latency_ratios(const LatencyReport& report) {
  return latency_ratios(report.rows);
}

// A ratio's median and range over the repeats of a run (NaN-free: repeats where the ratio is
// NaN are left out; all NaN when none has it).
struct RatioSpread {
  double median = 0.0, min = 0.0, max = 0.0;
  std::size_t repeats = 0;  // repeats that had the ratio
};
struct LatencyRatioSpread {
  std::string path;
  std::string transport;
  RatioSpread p50, p99, p99_block_median;
  std::string baseline = "raw";
};

inline RatioSpread ratio_spread(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  RatioSpread s;
  s.repeats = values.size();
  if (values.empty()) {
    s.median = s.min = s.max = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  std::sort(values.begin(), values.end());
  const std::size_t h = values.size() / 2;
  s.median = values.size() % 2 == 1 ? values[h] : 0.5 * (values[h - 1] + values[h]);
  s.min = values.front();
  s.max = values.back();
  return s;
}

// Every ratio of latency_ratios() with its median and range over report.repeats.
inline std::vector<LatencyRatioSpread> latency_ratio_spreads(const LatencyReport& report) {
  std::vector<LatencyRatioSpread> spreads;
  for (const LatencyRatio& pooled : latency_ratios(report.rows)) {
    std::vector<double> p50, p99, block;
    for (const std::vector<LatencyStats>& rows : report.repeats) {
      for (const LatencyRatio& r : latency_ratios(rows)) {
        if (r.path != pooled.path || r.transport != pooled.transport ||
            r.baseline != pooled.baseline) {
          continue;
        }
        p50.push_back(r.p50);
        p99.push_back(r.p99);
        block.push_back(r.p99_block_median);
      }
    }
    spreads.push_back({pooled.path, pooled.transport, ratio_spread(p50), ratio_spread(p99),
                       ratio_spread(block), pooled.baseline});
  }
  return spreads;
}

// The report as JSON (nlohmann::json, so every number reads back as written): the run's
// settings, one object per row, the ratios per path and transport; null where a path
// received nothing (JSON has no NaN).
std::string latency_json(const LatencyReport& report);

}  // namespace edgestamp
