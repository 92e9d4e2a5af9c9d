// The meters of `edgestamp scale` (scale_bench.cpp): the product's EstimatorHost timed
// through its probe, and a consumer that times every estimate, each able to read the CPU
// time of the thread Fast DDS calls it on. Internal to scale_bench.cpp.
#pragma once

#include <pthread.h>
#include <time.h>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <cstdint>
#include <memory>
#include <mutex>

#include "edgestamp/benchmarks/latency_bench.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimator_host.hpp"

namespace edgestamp::scale_meters {

namespace dds = eprosima::fastdds::dds;

inline constexpr long long kUnknown = -1;

inline long long cpu_ns(clockid_t clock) {
  timespec t{};
  if (clock_gettime(clock, &t) != 0) return kUnknown;
  return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

// The measured batches: by sequence number, exactly rate x seconds per axis after warm-up.
struct Window {
  std::uint64_t first_seq = 0, end_seq = 0;
  long long period_ns = 0;
  bool has(std::uint64_t seq) const { return seq >= first_seq && seq < end_seq; }
};

// A reader's listener that learns which thread Fast DDS calls it on, so that the thread's
// CPU clock can be read from outside. Callbacks and readers of the Result share `mutex_`.
template <typename Result>
class TimedListener : public dds::DataReaderListener {
 public:
  ~TimedListener() override {
    if (reader_ != nullptr) reader_->set_listener(nullptr);  // no callback while we go away
    std::lock_guard<std::mutex> lock(mutex_);
  }
  void start(const Window& window) {  // before the card starts, so before the first batch
    std::lock_guard<std::mutex> lock(mutex_);
    window_ = window;
  }
  // CPU time of the callback thread (kUnknown: no callback yet). With intraprocess delivery
  // that is the writer's thread: the host's time then shows in the card's.
  long long thread_cpu_ns() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return known_ ? cpu_ns(clock_) : kUnknown;
  }
  Result result() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return r_;
  }
  dds::DataReader* reader() const { return reader_; }

 protected:
  void note_thread() {  // with mutex_ held
    if (!known_) known_ = pthread_getcpuclockid(pthread_self(), &clock_) == 0;
  }
  mutable std::mutex mutex_;
  Window window_;
  dds::DataReader* reader_ = nullptr;
  Result r_;

 private:
  bool known_ = false;
  clockid_t clock_{};
};

struct HostResult {
  HostStats stats;
  TimeHistogram process, host, done, deliver;
  std::uint64_t batches = 0, estimates = 0, misses = 0;
  long long take_ns = 0, process_ns = 0, write_ns = 0;
};

// The product's EstimatorHost, timed through its probe: per sample (a batch, or a frame of
// every axis) take -> process -> write. A frame's stamps count for each of its batches.
class HostMeter final : public HostProbe {
 public:
  HostMeter(const RuntimeConfig& config, std::shared_ptr<const PluginLibrary> plugin,
            DdsContext& dds)
      : host_(config, std::move(plugin), dds) {
    host_.set_probe(this);
  }
  ~HostMeter() override { host_.set_probe(nullptr); }
  void start(const Window& window) {  // before the card starts, so before the first batch
    std::lock_guard<std::mutex> lock(mutex_);
    window_ = window;
  }
  void on_sample(const HostSampleTiming& t) override {  // the host's listener thread
    std::lock_guard<std::mutex> lock(mutex_);
    if (!known_) known_ = pthread_getcpuclockid(pthread_self(), &clock_) == 0;
    if (!window_.has(t.sequence)) return;
    r_.take_ns += t.taken_ns - t.take_start_ns;
    r_.process_ns += t.processed_ns - t.taken_ns;
    r_.write_ns += t.written_ns - t.processed_ns;
    r_.batches += t.batches;
    r_.estimates += t.estimates;
    for (std::size_t i = 0; i < t.batches; ++i) {
      r_.process.add((t.processed_ns - t.taken_ns) / static_cast<long long>(t.batches));
      r_.host.add(t.written_ns - t.taken_ns);
      r_.done.add(t.written_ns - t.publish_ns);
      r_.deliver.add(t.taken_ns - t.publish_ns);
    }
    if (t.written_ns - t.publish_ns > window_.period_ns) r_.misses += t.batches;
  }
  HostResult result() const {
    HostResult r;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      r = r_;
    }
    r.stats = host_.stats();
    return r;
  }
  long long thread_cpu_ns() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return known_ ? cpu_ns(clock_) : kUnknown;
  }
  EstimatorHost& host() { return host_; }

 private:
  mutable std::mutex mutex_;
  Window window_;
  HostResult r_;
  bool known_ = false;
  clockid_t clock_{};
  EstimatorHost host_;  // last: destroyed (and its listener stopped) before the rest
};

struct ConsumerResult {
  TimeHistogram latency;
  std::uint64_t received = 0, misses = 0;
};

// The controller's stand-in: takes every estimate and times each from its batch's publish
// stamp. Per estimate, not per set: behind a backlog Fast DDS hands out a keyed reader's
// samples instance by instance, so an axis's estimates do not arrive set by set. A set is
// late exactly when one of its estimates is; a repeat or a loss shows as received != written.
// Per period, a frame carries every estimate of the period: one latency per frame.
class Consumer final : public TimedListener<ConsumerResult> {
 public:
  explicit Consumer(DdsContext& dds) : per_period_(dds.settings().per_period()) {
    reader_ =
        dds.create_reader(per_period_ ? TopicKind::kEstimateFrames : TopicKind::kEstimates, this);
  }

  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    std::lock_guard<std::mutex> lock(mutex_);
    note_thread();
    if (per_period_) {
      while (reader->take_next_sample(&frame_, &info) == ReturnCode_t::RETCODE_OK) {
        const long long latency = steady_now_ns() - frame_.source_publish_time_ns();
        if (!info.valid_data || stale(frame_)) continue;
        count(frame_.source_sequence_number(), latency, frame_.estimates().size());
      }
      return;
    }
    msg::Estimate e;
    while (reader->take_next_sample(&e, &info) == ReturnCode_t::RETCODE_OK) {
      const long long latency = steady_now_ns() - e.source_publish_time_ns();
      if (!info.valid_data || (e.status() & status::kStale) != 0) continue;
      count(e.source_sequence_number(), latency, 1);
    }
  }

 private:
  // A late batch (past the deadline) has the host republish the last estimates flagged
  // STALE: not an answer to a batch, so neither counted nor timed (the host counts them).
  static bool stale(const msg::EstimateFrame& f) {
    return !f.estimates().empty() && (f.estimates().front().status() & status::kStale) != 0;
  }
  void count(std::uint64_t sequence, long long latency, std::size_t estimates) {
    r_.received += estimates;
    if (!window_.has(sequence)) return;
    r_.latency.add(latency);
    if (latency > window_.period_ns) r_.misses += estimates;
  }
  bool per_period_;
  msg::EstimateFrame frame_;  // reused: no allocation per frame
};

}  // namespace edgestamp::scale_meters
