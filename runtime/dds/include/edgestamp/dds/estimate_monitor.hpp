// Subscribes to estimates and ground truth and keeps, per axis and estimator, what a control
// engineer watches: rate, RMS error against the truth, latency percentiles, flagged samples,
// and how old the samples are when they arrive (a burst of old data shows, whatever its rate).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/latency_window.hpp"
#include "edgestamp/dds/sample_age.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct MonitorRow {
  std::uint32_t axis = 0;
  std::string estimator;
  std::uint64_t total = 0;    // estimates received since start (STALE republications aside)
  double rate_hz = 0.0;       // over the last window
  double rms_velocity = 0.0;  // against the truth of the same sample, last window
  double rms_acceleration = 0.0;
  double latency_p50_us = 0.0;  // batch publish -> estimate receive, last window
  double latency_p99_us = 0.0;
  std::uint64_t not_valid = 0;   // since start
  std::uint64_t flagged = 0;     // any host bit (gap, reset, invalid, STALE, LATE) since start
  std::uint64_t with_truth = 0;  // estimates of the window matched to a truth sample
  // Age of the sample instant at receipt (now - instant, sample_age.hpp): of the newest
  // estimate, and the median and maximum of the window. STALE republications not included.
  double age_newest_ms = 0.0;
  double age_p50_ms = 0.0;
  double age_max_ms = 0.0;
  std::uint64_t late = 0;   // flagged LATE by the host, since start
  std::uint64_t stale = 0;  // STALE republications, since start
};

class EstimateMonitor final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  // `on_estimate` (optional) sees every estimate as it arrives, e.g. for `echo`.
  EstimateMonitor(DdsContext& dds, bool with_truth,
                  std::function<void(const msg::Estimate&)> on_estimate = {});
  ~EstimateMonitor() override;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

  // The statistics of the window since the previous call (totals since start), sorted.
  std::vector<MonitorRow> take_window(double window_s);
  std::uint64_t received() const;  // fresh estimates: STALE republications not counted
  // Waits up to `timeout_s` for `count` matched writers of the estimates topic.
  bool wait_for_writers(int count, double timeout_s) const;

 private:
  struct Key {
    std::uint32_t axis;
    std::string estimator;
    bool operator<(const Key& o) const {
      return axis != o.axis ? axis < o.axis : estimator < o.estimator;
    }
  };
  struct Accumulator {
    MonitorRow row;
    std::uint64_t window_count = 0;
    double sum_sq_velocity = 0.0;
    double sum_sq_acceleration = 0.0;
    LatencyWindow latencies_us;
    SampleAge age;
    std::uint64_t last_sequence = 0;  // a smaller one is a new run of the card
    LatencyWindow ages_ms;
    double age_max_ms = 0.0;  // of the window: every sample, not only those ages_ms kept
  };
  struct Truth {
    double velocity;
    double acceleration;
  };

  void on_estimate(const msg::Estimate& e, long long received_ns);
  void take_frames(eprosima::fastdds::dds::DataReader* reader);  // per_period: unpacked

  std::function<void(const msg::Estimate&)> callback_;
  bool per_period_;
  mutable std::mutex mutex_;
  std::map<Key, Accumulator> rows_;
  std::map<std::pair<std::uint32_t, std::uint64_t>, Truth> truth_;  // (axis, sequence)
  std::uint64_t received_ = 0;
  eprosima::fastdds::dds::DataReader* estimates_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
};

// An aligned table of the rows, one line each, with a header.
std::string format_monitor(const std::vector<MonitorRow>& rows);

// What `echo` and `monitor` print (--format; monitor_format.cpp): the aligned table for a
// person, CSV (one header line first, then a line per row) or JSON Lines (one object per line,
// for jq or a script) for a program. Numbers in CSV and JSON are exact (%.17g); a value that
// is not finite is empty in CSV and null in JSON.
enum class OutputFormat { kTable, kCsv, kJson };
std::vector<std::string> output_format_names();             // table, csv, json
OutputFormat parse_output_format(const std::string& name);  // throws Error for another
// The monitor's window ending `t_s` seconds after the start; `header` for the first window.
std::string format_monitor(const std::vector<MonitorRow>& rows, OutputFormat format, double t_s,
                           bool header);
// One estimate as `echo` prints it (table: one aligned line; `header` only for CSV).
std::string format_estimate(const msg::Estimate& e, OutputFormat format, bool header);

}  // namespace edgestamp
