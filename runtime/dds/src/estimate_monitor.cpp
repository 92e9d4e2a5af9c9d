#include "edgestamp/dds/estimate_monitor.hpp"

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/frames.hpp"
#include "edgestamp/estimator.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

namespace {

constexpr std::uint32_t kHostBits = 0xFFFF0000u;
constexpr std::size_t kTruthKept = 20000;  // samples of truth kept to match late estimates

}  // namespace

EstimateMonitor::EstimateMonitor(DdsContext& dds, bool with_truth,
                                 std::function<void(const msg::Estimate&)> on_estimate)
    : callback_(std::move(on_estimate)), per_period_(dds.settings().per_period()) {
  if (with_truth) {
    truth_reader_ =
        dds.create_reader(per_period_ ? TopicKind::kTruthFrames : TopicKind::kTruth, this);
  }
  estimates_reader_ =
      dds.create_reader(per_period_ ? TopicKind::kEstimateFrames : TopicKind::kEstimates, this);
}

EstimateMonitor::~EstimateMonitor() {
  if (estimates_reader_ != nullptr) estimates_reader_->set_listener(nullptr);
  if (truth_reader_ != nullptr) truth_reader_->set_listener(nullptr);
  std::lock_guard<std::mutex> lock(mutex_);
}

void EstimateMonitor::on_data_available(dds::DataReader* reader) {
  if (per_period_) {
    take_frames(reader);
    return;
  }
  dds::SampleInfo info;
  if (reader == truth_reader_) {
    msg::GroundTruth truth;
    std::lock_guard<std::mutex> lock(mutex_);
    while (reader->take_next_sample(&truth, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      truth_[{truth.axis(), truth.sequence_number()}] = {truth.velocity(), truth.acceleration()};
      if (truth_.size() > kTruthKept) truth_.erase(truth_.begin());
    }
    return;
  }
  msg::Estimate estimate;
  while (reader->take_next_sample(&estimate, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    on_estimate(estimate, steady_now_ns());
    if (callback_) callback_(estimate);
  }
}

void EstimateMonitor::take_frames(dds::DataReader* reader) {
  dds::SampleInfo info;
  if (reader == truth_reader_) {
    msg::GroundTruthFrame frame;
    std::lock_guard<std::mutex> lock(mutex_);
    while (reader->take_next_sample(&frame, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      for (const msg::AxisTruth& t : frame.axes()) {
        truth_[{t.axis(), frame.sequence_number()}] = {t.velocity(), t.acceleration()};
        if (truth_.size() > kTruthKept) truth_.erase(truth_.begin());
      }
    }
    return;
  }
  msg::EstimateFrame frame;
  msg::Estimate estimate;
  while (reader->take_next_sample(&frame, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    const long long received_ns = steady_now_ns();
    for (std::size_t i = 0; i < frame.estimates().size(); ++i) {
      to_estimate(frame, i, estimate);
      on_estimate(estimate, received_ns);
      if (callback_) callback_(estimate);
    }
  }
}

void EstimateMonitor::on_estimate(const msg::Estimate& e, long long received_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  Accumulator& a = rows_[{e.axis(), std::string(e.estimator().data())}];
  a.row.axis = e.axis();
  a.row.estimator = e.estimator().data();
  if ((e.status() & status::kStale) != 0) {
    // A republished last estimate (the card went silent): not a new sample, so not in the
    // rate, the latency, the age or the error, only in the flags.
    ++a.row.not_valid;
    ++a.row.flagged;
    ++a.row.stale;
    return;
  }
  if ((e.status() & status::kLate) != 0) ++a.row.late;
  if (a.row.total == 0 || e.source_sequence_number() < a.last_sequence) a.age.restart();
  a.last_sequence = e.source_sequence_number();
  const double age_ms =
      a.age.observe(e.sample_time_s() * 1e9, e.source_publish_time_ns(), received_ns) / 1e6;
  a.row.age_newest_ms = age_ms;
  a.ages_ms.add(age_ms);
  a.age_max_ms = std::max(a.age_max_ms, age_ms);
  ++received_;
  ++a.row.total;
  ++a.window_count;
  if ((e.status() & status::kValid) == 0) ++a.row.not_valid;
  if ((e.status() & kHostBits) != 0) ++a.row.flagged;
  // One steady clock on one machine: the latency is only meaningful when both ends share it.
  a.latencies_us.add(static_cast<double>(received_ns - e.source_publish_time_ns()) / 1e3);
  const auto truth = truth_.find({e.axis(), e.source_sequence_number()});
  if (truth != truth_.end()) {
    a.sum_sq_velocity += std::pow(e.velocity() - truth->second.velocity, 2);
    a.sum_sq_acceleration += std::pow(e.acceleration() - truth->second.acceleration, 2);
    ++a.row.with_truth;
  }
}

std::vector<MonitorRow> EstimateMonitor::take_window(double window_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<MonitorRow> rows;
  for (auto& [key, a] : rows_) {
    MonitorRow row = a.row;
    row.rate_hz = window_s > 0.0 ? static_cast<double>(a.window_count) / window_s : 0.0;
    const double matched = static_cast<double>(a.row.with_truth);
    row.rms_velocity = matched > 0 ? std::sqrt(a.sum_sq_velocity / matched) : 0.0;
    row.rms_acceleration = matched > 0 ? std::sqrt(a.sum_sq_acceleration / matched) : 0.0;
    row.latency_p50_us = a.latencies_us.percentile(0.50);
    row.latency_p99_us = a.latencies_us.percentile(0.99);
    row.age_p50_ms = a.ages_ms.percentile(0.50);
    row.age_max_ms = a.age_max_ms;
    rows.push_back(row);
    a.ages_ms.clear();
    a.age_max_ms = 0.0;
    a.window_count = 0;
    a.sum_sq_velocity = 0.0;
    a.sum_sq_acceleration = 0.0;
    a.row.with_truth = 0;
    a.latencies_us.clear();
  }
  return rows;
}

std::uint64_t EstimateMonitor::received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

bool EstimateMonitor::wait_for_writers(int count, double timeout_s) const {
  return wait_for_matches(estimates_reader_, count, timeout_s);
}

std::string format_monitor(const std::vector<MonitorRow>& rows) {
  std::string out;
  char line[320];
  // The age of the sample instant (newest, median and maximum of the window) next to the
  // rate: a burst of old samples has a fine rate, and only its age (and LATE) gives it away.
  constexpr const char* kHeader =
      "%-5s %-16s %9s %8s %12s %14s %9s %9s %9s %9s %9s %9s %8s %7s %7s\n";
  std::snprintf(line, sizeof line, kHeader, "axis", "estimator", "total", "rate/s", "rms vel",
                "rms acc", "lat p50", "lat p99", "age", "age p50", "age max", "not valid",
                "flagged", "LATE", "STALE");
  out += line;
  std::snprintf(line, sizeof line, kHeader, "", "", "", "[Hz]", "[rad/s]", "[rad/s2]", "[us]",
                "[us]", "[ms]", "[ms]", "[ms]", "", "", "", "");
  out += line;
  for (const MonitorRow& r : rows) {
    std::snprintf(
        line, sizeof line,
        "%-5u %-16.16s %9llu %8.0f %12.3e %14.3e %9.1f %9.1f %9.3f %9.3f %9.3f %9llu "
        "%8llu %7llu %7llu\n",
        r.axis, r.estimator.c_str(), static_cast<unsigned long long>(r.total), r.rate_hz,
        r.rms_velocity, r.rms_acceleration, r.latency_p50_us, r.latency_p99_us, r.age_newest_ms,
        r.age_p50_ms, r.age_max_ms, static_cast<unsigned long long>(r.not_valid),
        static_cast<unsigned long long>(r.flagged), static_cast<unsigned long long>(r.late),
        static_cast<unsigned long long>(r.stale));
    out += line;
  }
  return out;
}

}  // namespace edgestamp
