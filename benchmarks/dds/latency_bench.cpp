#include "edgestamp/benchmarks/latency_bench.hpp"

#include <unistd.h>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "edgestamp/benchmarks/demo_config.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/percentile.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "edgestamp/dds/reader_thread.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

namespace {

using Clock = std::chrono::steady_clock;

// Losses in a row after which a path counts as broken: its remaining samples are lost
// without waiting, so a dead link costs seconds rather than samples x timeout.
constexpr std::size_t kGiveUpAfter = 20;
constexpr double kMatchTimeoutS = 10.0;
constexpr long long kNotYet = -1;

template <typename Entity>
bool matched(Entity* entity) {
  return wait_for_matches(entity, 1, kMatchTimeoutS);
}

// The subscriber role, identical for every path: stamps every estimate as it is taken and,
// once all `per_batch` estimates of a batch are in, records that batch's latency. With
// dds.zero_copy it takes loans, as a controller on data-sharing would.
class Receiver final : public dds::DataReaderListener {
 public:
  Receiver(DdsContext& dds, std::size_t per_batch, std::size_t batches)
      : per_batch_(per_batch),
        loans_(dds.loans()),
        count_(batches, 0),
        latency_ns_(batches, kNotYet),
        host_ns_(batches, 0) {
    const bool waitset = dds.settings().reader == ReaderWakeup::kWaitSet;
    reader_ = dds.create_reader(TopicKind::kEstimates, this, !waitset);
    if (waitset) {
      thread_ = std::make_unique<ReaderThread>(
          reader_, [this](dds::DataReader* reader) { on_data_available(reader); });
    }
  }
  ~Receiver() override {
    thread_.reset();
    reader_->set_listener(nullptr);  // no callback may run while this object goes away
    std::lock_guard<std::mutex> lock(mutex_);
  }

  void on_data_available(dds::DataReader* reader) override {
    if (loans_) {
      take_loans(reader);
      return;
    }
    msg::Estimate e;
    dds::SampleInfo info;
    while (reader->take_next_sample(&e, &info) == ReturnCode_t::RETCODE_OK) {
      const long long now = steady_now_ns();
      if (!info.valid_data) continue;
      record(e.source_sequence_number(), now - e.source_publish_time_ns(), e.host_processing_ns());
    }
  }

  bool wait(std::size_t k, Clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    return done_.wait_until(lock, until, [&] { return latency_ns_[k] != kNotYet; });
  }
  std::pair<long long, long long> result(std::size_t k) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {latency_ns_[k], host_ns_[k]};
  }
  dds::DataReader* reader() const { return reader_; }

 private:
  void take_loans(dds::DataReader* reader) {
    FASTDDS_SEQUENCE(EstimateSeq, msg::Estimate);
    EstimateSeq estimates;
    dds::SampleInfoSeq infos;
    while (reader->take(estimates, infos) == ReturnCode_t::RETCODE_OK) {
      const long long now = steady_now_ns();
      for (dds::LoanableCollection::size_type i = 0; i < estimates.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const msg::Estimate& e = estimates[i];
        const std::uint64_t k = e.source_sequence_number();
        const long long latency_ns = now - e.source_publish_time_ns();
        const long long host_ns = e.host_processing_ns();
        // Overwritten in the writer's pool while being read: not what was sent, so lost.
        if (reader->is_sample_valid(&estimates[i], &infos[i])) record(k, latency_ns, host_ns);
      }
      reader->return_loan(estimates, infos);
    }
  }

  void record(std::uint64_t k, long long latency_ns, long long host_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (k >= count_.size() || ++count_[k] != per_batch_) return;
    latency_ns_[k] = latency_ns;
    host_ns_[k] = host_ns;
    done_.notify_all();
  }

  std::size_t per_batch_;
  bool loans_;
  mutable std::mutex mutex_;
  std::condition_variable done_;
  std::vector<std::size_t> count_;  // estimates received per batch (index = sequence)
  std::vector<long long> latency_ns_;
  std::vector<long long> host_ns_;
  dds::DataReader* reader_ = nullptr;
  std::unique_ptr<ReaderThread> thread_;  // dds.reader: waitset
};

// The baseline: what Fast DDS alone costs for the same traffic. It replies from the reader's
// callback as the host does, with as many Estimate samples as the pipeline has estimators
// (same payloads, same keyed instances), and nothing else: no checks, decoding or estimation.
// With the path's settings' loans and waitset it takes and writes as the host then does.
class RawRelay final : public dds::DataReaderListener {
 public:
  RawRelay(DdsContext& dds, const std::vector<EstimatorConfig>& estimators, std::uint32_t axis)
      : replies_(estimators.size()), loans_(dds.loans()) {
    for (std::size_t i = 0; i < replies_.size(); ++i) {
      std::array<char, 32> name{};
      std::strncpy(name.data(), estimators[i].spec.name.c_str(), name.size() - 1);
      replies_[i].axis(axis);
      replies_[i].estimator(name);
    }
    writer_ = dds.create_writer(TopicKind::kEstimates);
    const bool waitset = dds.settings().reader == ReaderWakeup::kWaitSet;
    reader_ = dds.create_reader(TopicKind::kEvents, this, !waitset);
    if (waitset) {
      thread_ = std::make_unique<ReaderThread>(
          reader_, [this](dds::DataReader* reader) { on_data_available(reader); });
    }
  }
  ~RawRelay() override {
    thread_.reset();
    reader_->set_listener(nullptr);
    std::lock_guard<std::mutex> lock(mutex_);
  }

  void on_data_available(dds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);  // as the host holds its own: same cost
    if (loans_) {
      FASTDDS_SEQUENCE(BatchSeq, msg::EncoderEventBatch);
      BatchSeq batches;
      dds::SampleInfoSeq infos;
      while (reader->take(batches, infos) == ReturnCode_t::RETCODE_OK) {
        for (dds::LoanableCollection::size_type i = 0; i < batches.length(); ++i) {
          if (infos[i].valid_data)
            reply(batches[i].sequence_number(), batches[i].publish_time_ns());
        }
        reader->return_loan(batches, infos);
      }
      return;
    }
    dds::SampleInfo info;
    while (reader->take_next_sample(&batch_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) reply(batch_.sequence_number(), batch_.publish_time_ns());
    }
  }
  dds::DataReader* reader() const { return reader_; }
  dds::DataWriter* writer() const { return writer_; }

 private:
  void reply(std::uint64_t sequence, long long publish_ns) {
    for (msg::Estimate& r : replies_) {
      r.source_sequence_number(sequence);
      r.source_publish_time_ns(publish_ns);
      write_sample(writer_, loans_, r, [&](msg::Estimate& m) { m = r; });
    }
  }

  std::mutex mutex_;
  msg::EncoderEventBatch batch_;
  std::vector<msg::Estimate> replies_;
  bool loans_ = false;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::unique_ptr<ReaderThread> thread_;  // dds.reader: waitset
};

// One path's three roles, each its own participant. The contexts are declared first so
// that they outlive the listeners that use their entities.
struct Path {
  std::string name;
  std::unique_ptr<DdsContext> receiver_dds, middle_dds, card_dds;
  std::unique_ptr<Receiver> receiver;
  std::unique_ptr<EstimatorHost> host;  // pipeline
  std::unique_ptr<RawRelay> relay;      // raw
  std::unique_ptr<CounterCard> card;
  dds::DataWriter* events = nullptr;
  bool loans = false;  // the card writes loaned samples (dds.zero_copy)
  std::uint32_t axis = 0;
  RawBatch raw;
  msg::EncoderEventBatch message;
  std::size_t next = 0;  // next batch to publish: its sequence number and sample index
  std::size_t lost_in_row = 0;
};

// How a path's DDS differs from the configuration's.
enum class PathDds {
  kConfigured,  // the config's QoS, copies, its reader wake-up: raw and pipeline
  kZeroCopy,    // that, with data-sharing and loans (--zero-copy)
  kLowLatency,  // dds.profile: low_latency on top of the config (--profile low_latency)
};

std::unique_ptr<Path> make_path(const std::string& name, Transport transport, PathDds kind,
                                int domain, const RuntimeConfig& config,
                                const std::shared_ptr<const PluginLibrary>& plugin,
                                std::size_t batches) {
  DdsSettings s = config.dds;
  s.domain_id = domain;
  s.transport = transport;
  // Per path, whatever the configuration says: raw and pipeline are the default path.
  s.zero_copy = kind == PathDds::kZeroCopy;
  if (kind == PathDds::kLowLatency) s = with_profile(s, DdsProfile::kLowLatency);
  const bool zero_copy = s.zero_copy;
  if (zero_copy) {
    // Keyless topics keep `depth` samples for the whole topic, not per instance, and the
    // writer's pool is the only buffer (no transport queue behind it): the same history per
    // estimator as the keyed paths, or a receiver stall of 5 ms overwrites estimates.
    s.estimates.depth *= static_cast<int>(config.estimators.size());
  }
  s.profiles_file.clear();  // the benchmark defines the transports, not an XML profile
  // Topics of their own: both paths live in one domain and must not hear each other.
  s.topic_prefix += "latency/" + name + "/";
  auto p = std::make_unique<Path>();
  p->name = name;
  const std::string role = "edgestamp_latency_" + name;
  p->receiver_dds = std::make_unique<DdsContext>(s, role + "_subscriber", config.rate_hz);
  p->receiver = std::make_unique<Receiver>(*p->receiver_dds, config.estimators.size(), batches);
  p->middle_dds = std::make_unique<DdsContext>(s, role + "_host", config.rate_hz);
  if (plugin) {
    RuntimeConfig host_config = config;
    host_config.dds = s;  // the host reads its reader wake-up and liveliness from here
    p->host = std::make_unique<EstimatorHost>(host_config, plugin, *p->middle_dds);
  } else {
    p->relay = std::make_unique<RawRelay>(*p->middle_dds, config.estimators, config.axes[0].id);
  }
  p->card_dds = std::make_unique<DdsContext>(s, role + "_card", config.rate_hz);
  p->events = p->card_dds->create_writer(TopicKind::kEvents);
  p->loans = zero_copy;
  p->card = make_card(config.axes[0].card);
  p->axis = config.axes[0].id;
  // Both sides of both links: a sample sent before its reader matched would be lost.
  const bool ok = matched(p->events) && matched(p->receiver->reader()) &&
                  (p->host ? p->host->wait_for_writers(1, kMatchTimeoutS) &&
                                 p->host->wait_for_estimate_readers(1, kMatchTimeoutS)
                           : matched(p->relay->reader()) && matched(p->relay->writer()));
  if (!ok) {
    throw Error("latency: the " + name + " path did not match within 10 s over " +
                transport_name(transport) + " on domain " + std::to_string(domain) +
                (transport == Transport::kUdp ? " (at most two UDP runs per process)" : ""));
  }
  return p;
}

// Publishes `count` batches, paced at the rate (0: each one once the previous one's
// estimates are in), then waits for the stragglers at most timeout_s after the last write.
void run_block(Path& p, std::size_t count, const LatencyOptions& o) {
  const bool paced = o.rate_hz > 0.0;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(paced ? 1.0 / o.rate_hz : 0.0));
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
  const auto note = [&p](bool arrived) { p.lost_in_row = arrived ? 0 : p.lost_in_row + 1; };
  const std::size_t first = p.next;
  const auto start = Clock::now();
  auto last_write = start;
  for (std::size_t i = 0; i < count; ++i) {
    if (o.stop != nullptr && o.stop->load()) throw Error("latency: interrupted");
    const std::size_t k = p.next++;
    if (p.lost_in_row >= kGiveUpAfter) continue;  // broken: lost without waiting
    if (!p.card->next(p.raw)) {
      throw Error("latency: the card ran out after " + std::to_string(k) +
                  " batches: raise card.duration_s");
    }
    if (!p.loans) to_message(p.axis, p.raw, p.card->properties(), p.message);
    // Absolute deadlines, as the card node paces: a late batch does not delay the rest.
    if (paced) std::this_thread::sleep_until(start + period * static_cast<long>(i));
    last_write = Clock::now();
    const long long stamp =
        std::chrono::duration_cast<std::chrono::nanoseconds>(last_write.time_since_epoch()).count();
    // A refused write shows as a lost sample.
    if (p.loans) {
      // Stamped first: taking the loan and building the batch in it count in this path's
      // latency, as the serialization inside write() counts in the others' (building, tens
      // of ns, is outside theirs: a bias against this path, not for it).
      write_sample(p.events, true, p.message, [&](msg::EncoderEventBatch& m) {
        to_message(p.axis, p.raw, p.card->properties(), m);
        m.publish_time_ns(stamp);
      });
    } else {
      p.message.publish_time_ns(stamp);
      p.events->write(&p.message);
    }
    if (!paced) note(p.receiver->wait(k, last_write + timeout));
  }
  if (!paced) return;
  for (std::size_t k = first; k < p.next; ++k) note(p.receiver->wait(k, last_write + timeout));
}

// The statistics of repeats [first, first + count): each repeat is o.warmup batches
// (discarded) and then o.samples measured ones, in blocks of o.block.
LatencyStats collect(const Path& p, Transport transport, const LatencyOptions& o, std::size_t first,
                     std::size_t count) {
  const auto timeout_ns = static_cast<long long>(o.timeout_s * 1e9);
  std::vector<double> latency_us;
  std::vector<double> host_us;
  std::vector<double> block_p99_us;
  std::vector<double> block_us;
  std::size_t lost = 0;
  const std::size_t block = std::min(o.block, o.samples);
  const std::size_t per_repeat = o.warmup + o.samples;
  for (std::size_t r = first; r < first + count; ++r) {
    const std::size_t begin = r * per_repeat + o.warmup;
    const std::size_t end = std::min((r + 1) * per_repeat, p.next);
    for (std::size_t k = begin; k < end; ++k) {
      const auto [latency_ns, host_ns] = p.receiver->result(k);
      if (latency_ns == kNotYet || latency_ns > timeout_ns) {
        ++lost;
      } else {
        latency_us.push_back(static_cast<double>(latency_ns) / 1e3);
        host_us.push_back(static_cast<double>(host_ns) / 1e3);
        block_us.push_back(latency_us.back());
      }
      if ((k - begin + 1) % block == 0 || k + 1 == end) {
        block_p99_us.push_back(percentile(block_us, 0.99));  // NaN for a block without samples
        block_us.clear();
      }
    }
  }
  LatencyStats s = latency_stats(p.name, transport_name(transport), std::move(latency_us), lost,
                                 std::move(host_us));
  s.block_p99_us = std::move(block_p99_us);
  return s;
}

}  // namespace

int default_latency_domain() { return 1 + static_cast<int>(::getpid() % 232); }

LatencyStats latency_stats(std::string path, std::string transport, std::vector<double> latency_us,
                           std::size_t lost, std::vector<double> host_us) {
  LatencyStats s;
  s.path = std::move(path);
  s.transport = std::move(transport);
  s.samples = latency_us.size();
  s.lost = lost;
  if (latency_us.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.stdev_us = s.mean_us = s.min_us = s.p50_us = s.p90_us = s.p99_us = s.p9999_us = s.max_us =
        s.host_p50_us = nan;
    return s;
  }
  std::sort(latency_us.begin(), latency_us.end());
  double sum = 0.0;
  for (double v : latency_us) sum += v;
  const double n = static_cast<double>(latency_us.size());
  s.mean_us = sum / n;
  double squares = 0.0;
  for (double v : latency_us) squares += (v - s.mean_us) * (v - s.mean_us);
  s.stdev_us = latency_us.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  s.min_us = latency_us.front();
  s.max_us = latency_us.back();
  s.p50_us = percentile_of_sorted(latency_us, 0.50);
  s.p90_us = percentile_of_sorted(latency_us, 0.90);
  s.p99_us = percentile_of_sorted(latency_us, 0.99);
  s.p9999_us = percentile_of_sorted(latency_us, 0.9999);
  s.host_p50_us = host_us.empty() ? 0.0 : percentile(host_us, 0.50);
  return s;
}

LatencyReport run_latency(const LatencyOptions& o) {
  if (o.samples == 0 || o.block == 0 || o.repeat == 0) {
    throw Error("latency: samples, block and repeat must be >= 1");
  }
  if (!(o.rate_hz >= 0.0) || !std::isfinite(o.rate_hz)) throw Error("latency: rate must be >= 0");
  if (!(o.timeout_s > 0.0)) throw Error("latency: the timeout must be > 0");
  RuntimeConfig config = load_runtime_config(benchmark_config(o.config, o.overrides));
  if (config.estimators.empty()) throw Error(config.file + ": estimators: list at least one");
  config.axes.erase(config.axes.begin() + 1, config.axes.end());  // one batch per period
  const auto plugin = PluginLibrary::open(resolve_plugin_path(o.plugin, config.plugin));
  LatencyReport report;
  report.estimates_per_batch = config.estimators.size();
  report.domain_id = o.domain_id >= 0 ? o.domain_id : default_latency_domain();
  report.rate_hz = o.rate_hz;
  report.warmup = o.warmup;
  report.samples = o.samples;
  report.block = std::min(o.block, o.samples);
  report.repeat = o.repeat;
  report.repeats.resize(o.repeat);
  report.timeout_s = o.timeout_s;
  report.order =
      "per transport: " + std::to_string(o.warmup) +
      " warm-up batches per path (discarded), then blocks of " + std::to_string(report.block) +
      " alternating raw, pipeline" + (o.zero_copy ? ", pipeline-zero-copy" : "") +
      (o.low_latency ? ", raw-low_latency, low_latency" : "") +
      (o.repeat > 1
           ? "; all of it " + std::to_string(o.repeat) + " times in a row on the same participants"
           : std::string());
  // UDP first: Fast DDS numbers a process's participants without reusing numbers, and UDP
  // discovery (unicast peers at the ports of the first 16) never finds the 17th on.
  std::vector<Transport> transports = o.transports;
  std::stable_partition(transports.begin(), transports.end(),
                        [](Transport t) { return t == Transport::kUdp; });
  const auto start = Clock::now();
  for (Transport transport : transports) {
    // All paths alive at once, on topics of their own, so that they take turns in blocks
    // under the same machine load; the transports run one after the other because Fast
    // DDS's intraprocess switch is process-wide.
    const std::size_t batches = o.repeat * (o.warmup + o.samples);
    std::vector<std::unique_ptr<Path>> owned;
    const int domain = report.domain_id;
    owned.push_back(
        make_path("raw", transport, PathDds::kConfigured, domain, config, nullptr, batches));
    owned.push_back(
        make_path("pipeline", transport, PathDds::kConfigured, domain, config, plugin, batches));
    if (o.zero_copy) {
      owned.push_back(make_path("pipeline-zero-copy", transport, PathDds::kZeroCopy, domain, config,
                                plugin, batches));
    }
    if (o.low_latency) {
      owned.push_back(make_path("raw-low_latency", transport, PathDds::kLowLatency, domain, config,
                                nullptr, batches));
      owned.push_back(make_path("low_latency", transport, PathDds::kLowLatency, domain, config,
                                plugin, batches));
    }
    std::vector<Path*> paths;
    for (const auto& p : owned) paths.push_back(p.get());
    for (std::size_t r = 0; r < o.repeat; ++r) {
      for (Path* p : paths) run_block(*p, o.warmup, o);
      for (std::size_t done = 0; done < o.samples; done += report.block) {
        for (Path* p : paths) run_block(*p, std::min(report.block, o.samples - done), o);
      }
    }
    for (Path* p : paths) report.rows.push_back(collect(*p, transport, o, 0, o.repeat));
    for (std::size_t r = 0; r < o.repeat; ++r) {
      for (Path* p : paths) report.repeats[r].push_back(collect(*p, transport, o, r, 1));
    }
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace edgestamp
