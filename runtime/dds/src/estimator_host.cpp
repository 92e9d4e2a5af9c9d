#include "edgestamp/dds/estimator_host.hpp"

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <thread>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/encoder_identity.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/frames.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

namespace {

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

// A keyless topic (dds.zero_copy, naming ros2) may give samples an unset instance handle,
// one instance for every card (seen with frames: a silent card's axes were never flagged
// while another card ran, Ros2Stale in tests/dds/test_ros2_naming.cpp). Each axis (each card's
// frame) gets a handle of its own then, as on a keyed topic; a keyed topic's handles are always
// set, so none is taken.
dds::InstanceHandle_t own_instance(const dds::InstanceHandle_t& handle, std::uint32_t id) {
  if (handle.isDefined()) return handle;
  dds::InstanceHandle_t own;
  for (std::size_t i = 0; i < 4; ++i) {
    own.value[i] = static_cast<eprosima::fastrtps::rtps::octet>(id >> (8 * i));
  }
  return own;
}

}  // namespace

EstimatorHost::EstimatorHost(const RuntimeConfig& config,
                             std::shared_ptr<const PluginLibrary> plugin, DdsContext& dds)
    : config_(config), plugin_(std::move(plugin)) {
  if (config.estimators.empty() && config.axes.empty()) {
    throw Error(config.file + ": estimators: list at least one estimator");
  }
  // Every configured axis's chain now, against the card its config describes (simulated or
  // replay), with its learned state: a bad parameter or table fails at start-up, never on
  // the listener thread. An axis that appears later gets the top-level estimators.
  for (const AxisEntry& axis : config.axes) {
    if (axis.estimators.empty()) {
      throw Error(config.file + ": estimators: list at least one estimator (for " +
                  axis_name(axis.id) + ")");
    }
    auto pipeline = std::make_unique<AxisPipeline>(axis.id, axis.estimators, *plugin_);
    pipeline->prepare(card_properties(axis.card), encoder_identity(axis.card));
    axes_.emplace(axis.id, std::move(pipeline));
  }
  for (const EstimatorConfig& e : config.estimators) frame_names_.push_back(e.spec.name);
  for (const AxisEntry& axis : config.axes) {
    for (const EstimatorConfig& e : axis.estimators) {
      if (std::find(frame_names_.begin(), frame_names_.end(), e.spec.name) == frame_names_.end()) {
        frame_names_.push_back(e.spec.name);
      }
    }
  }
  for (const std::string& name : frame_names_) {
    if (name.size() > 31) {
      throw Error(config.file + ": estimators: name '" + name +
                  "' is longer than the 31 characters the wire type holds");
    }
  }
  loans_ = dds.loans();
  per_period_ = config.dds.per_period();
  if (per_period_) {
    if (frame_names_.size() > msg::MAX_FRAME_ESTIMATORS) {
      throw Error(config.file + ": estimators: an estimate frame holds at most " +
                  std::to_string(msg::MAX_FRAME_ESTIMATORS) +
                  " estimator names, of all axes together (dds.samples: per_period)");
    }
    set_estimator_names(frame_names_, estimate_frame_);
  }
  for (auto& [id, pipeline] : axes_) {
    index_frame_names(*pipeline);
    pipeline->use_builder(&builder_);
    pipeline->flag_late_after(config.dds.stale_after_periods);
  }
  writer_ = dds.create_writer(per_period_ ? TopicKind::kEstimateFrames : TopicKind::kEstimates);
  const bool waitset = config.dds.reader == ReaderWakeup::kWaitSet;
  reader_ =
      dds.create_reader(per_period_ ? TopicKind::kEventFrames : TopicKind::kEvents, this, !waitset);
  if (waitset) {
    reader_thread_ = std::make_unique<ReaderThread>(
        reader_, [this](eprosima::fastdds::dds::DataReader* reader) { on_data_available(reader); });
  }
  const auto ns = [](double seconds) {
    return static_cast<long long>(std::llround(seconds * 1e9));
  };
  const long long stale_after_ns = ns(config.dds.stale_after_periods / config.rate_hz);
  // Best-effort writers have AUTOMATIC liveliness (dds_context.cpp): nothing to assert.
  const bool manual_liveliness = config.dds.transport != Transport::kIntraprocess &&
                                 config.dds.estimates.lease_s > 0.0 &&
                                 config.dds.estimates.reliable;
  const long long assert_every_ns = manual_liveliness ? ns(config.dds.estimates.lease_s / 3.0) : 0;
  if (stale_after_ns > 0 || assert_every_ns > 0) {
    watchdog_ = std::thread(
        [this, stale_after_ns, assert_every_ns] { watch(stale_after_ns, assert_every_ns); });
  }
}

EstimatorHost::~EstimatorHost() {
  reader_thread_.reset();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  // The listener must not run while this object goes away.
  if (reader_ != nullptr) reader_->set_listener(nullptr);
  std::lock_guard<std::mutex> lock(mutex_);
}

AxisPipeline& EstimatorHost::pipeline(std::uint32_t axis) {
  auto it = axes_.find(axis);
  if (it == axes_.end()) {
    it = axes_
             .emplace(axis,
                      std::make_unique<AxisPipeline>(axis, estimators_of(config_, axis), *plugin_))
             .first;
    index_frame_names(*it->second);
    it->second->use_builder(&builder_);
    it->second->flag_late_after(config_.dds.stale_after_periods);
  }
  return *it->second;
}

void EstimatorHost::index_frame_names(AxisPipeline& pipeline) const {
  pipeline.frame_indices.clear();
  for (const EstimatorConfig& e : pipeline.estimators()) {
    const auto it = std::find(frame_names_.begin(), frame_names_.end(), e.spec.name);
    pipeline.frame_indices.push_back(static_cast<std::uint16_t>(it - frame_names_.begin()));
  }
}

std::size_t EstimatorHost::save_learned_state() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t written = 0;
  std::string first_failure;
  for (auto& [axis, pipeline] : axes_) {
    try {
      written += pipeline->save_learned_state();
    } catch (const Error& e) {
      if (first_failure.empty()) first_failure = e.what();
    }
  }
  // The first failure is reported; every other table was still tried. Saving is the run's
  // last step, so a failure is a run-time one (exit 1).
  if (!first_failure.empty()) throw RuntimeFailure(first_failure);
  return written;
}

void EstimatorHost::set_probe(HostProbe* probe) {
  std::lock_guard<std::mutex> lock(mutex_);
  probe_ = probe;
}

void EstimatorHost::on_data_available(dds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (per_period_) {
    take_frames(reader);
  } else if (loans_) {
    take_loans(reader);
  } else {
    take_copies(reader);
  }
}

void EstimatorHost::take_copies(dds::DataReader* reader) {
  msg::EncoderEventBatch batch;
  dds::SampleInfo info;
  for (;;) {
    const long long start = probe_stamp();
    if (reader->take_next_sample(&batch, &info) != ReturnCode_t::RETCODE_OK) break;
    if (!info.valid_data) continue;
    const long long taken = steady_now_ns();
    learn_instance(info.instance_handle, batch.axis(), taken);
    handle(wire_batch(batch), info.publication_handle, start, taken);
  }
}

void EstimatorHost::take_frames(dds::DataReader* reader) {
  dds::SampleInfo info;
  for (;;) {
    const long long start = probe_stamp();
    if (reader->take_next_sample(&frame_, &info) != ReturnCode_t::RETCODE_OK) break;
    if (!info.valid_data) continue;
    const long long taken = steady_now_ns();
    learn_frame_instance(info.instance_handle, frame_, taken);
    handle_frame(frame_, info.publication_handle, start, taken);
  }
}

void EstimatorHost::take_loans(dds::DataReader* reader) {
  FASTDDS_SEQUENCE(BatchSeq, msg::EncoderEventBatch);
  BatchSeq batches;
  dds::SampleInfoSeq infos;
  while (reader->take(batches, infos) == ReturnCode_t::RETCODE_OK) {
    for (dds::LoanableCollection::size_type i = 0; i < batches.length(); ++i) {
      if (!infos[i].valid_data) continue;
      // A data-sharing writer keeps `depth` samples in its pool and then reuses the oldest:
      // a reader that far behind may have read one half overwritten. So the header and the
      // used events are taken out of the loan first and checked after, and the pipeline
      // sees exactly what was sent; a dropped batch shows as a sequence gap.
      WireBatch batch = wire_batch(batches[i]);
      const std::size_t used = std::min(batch.event_count, batch.event_capacity);
      std::copy_n(batch.events, used, loaned_events_.begin());
      batch.events = loaned_events_.data();
      if (!reader->is_sample_valid(&batches[i], &infos[i])) continue;
      const long long now = steady_now_ns();
      learn_instance(infos[i].instance_handle, batch.axis, now);
      handle(batch, infos[i].publication_handle, now, now);  // as with copies: not counted
    }
    reader->return_loan(batches, infos);
  }
}

void EstimatorHost::learn_instance(const dds::InstanceHandle_t& handle, std::uint32_t axis,
                                   long long taken_ns) {
  Instance& instance = instances_[own_instance(handle, axis)];
  // One axis per instance (keyed, or own_instance of a keyless topic).
  if (std::find(instance.axes.begin(), instance.axes.end(), axis) == instance.axes.end()) {
    instance.axes.push_back(axis);
  }
  instance.last_ns = taken_ns;
  instance.stale = false;
}

void EstimatorHost::learn_frame_instance(const dds::InstanceHandle_t& handle,
                                         const msg::EncoderEventFrame& frame, long long taken_ns) {
  Instance& instance = instances_[own_instance(handle, frame.card())];
  instance.last_ns = taken_ns;
  instance.stale = false;
  std::vector<std::uint32_t>& axes = instance.axes;
  // The card's first axis leads the list (the frame key); refreshed when its axes change.
  if (axes.size() == frame.axes().size() && !axes.empty() && axes[0] == frame.card()) return;
  axes.clear();
  axes.push_back(frame.card());
  for (const msg::AxisEvents& axis : frame.axes()) {
    if (axis.axis() != frame.card()) axes.push_back(axis.axis());
  }
}

void EstimatorHost::watch(long long stale_after_ns, long long assert_every_ns) {
  // Checks twice per stale_after: an axis is flagged within 1.5 x stale_after of its last
  // batch. Fast DDS's deadline QoS would do the same per instance, but re-arms a timer on
  // every sample: at 4 kHz that cost a core (docs/benchmarks.md).
  long long interval_ns = std::numeric_limits<long long>::max();
  if (stale_after_ns > 0) interval_ns = std::max(stale_after_ns / 2, 100'000LL);
  if (assert_every_ns > 0) interval_ns = std::min(interval_ns, assert_every_ns);
  const auto interval = std::chrono::nanoseconds(interval_ns);
  std::uint64_t written_before = 0;
  StaleWrites writes;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, interval);
    if (stopping_) break;
    const long long now = steady_now_ns();
    writes.clear();
    for (auto& [handle, instance] : instances_) {
      if (stale_after_ns <= 0 || instance.stale || instance.last_ns == 0 ||
          now - instance.last_ns <= stale_after_ns) {
        continue;
      }
      instance.stale = true;
      collect_stale(instance.axes, writes);
    }
    const std::uint64_t written = stats_.estimates + stats_.stale_estimates;
    // The writes without the data lock: the listener thread needs it for the next batch, and
    // a write may call a same-process reader's listener, which must not wait for this one.
    lock.unlock();
    write_stale(writes);
    // A write asserts liveliness; an idle host (no card, or a silent one) says it lives on.
    if (assert_every_ns > 0 && written == written_before) {
      const std::lock_guard<std::mutex> writing(write_mutex_);
      writer_->assert_liveliness();
    }
    lock.lock();
    written_before = written;
  }
}

void EstimatorHost::on_requested_deadline_missed(dds::DataReader* reader,
                                                 const dds::RequestedDeadlineMissedStatus& s) {
  (void)reader;
  StaleWrites writes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.deadline_misses;
    // The axes of the instance that missed (an axis, or a card's frame).
    const auto known = instances_.find(s.last_instance_handle);
    if (known != instances_.end()) {
      known->second.stale = true;
      collect_stale(known->second.axes, writes);
    }
  }
  write_stale(writes);
}

void EstimatorHost::StaleWrites::clear() {
  estimates.clear();
  frames.clear();
  axes = 0;
}

void EstimatorHost::collect_stale(const std::vector<std::uint32_t>& axes, StaleWrites& writes) {
  msg::EstimateFrame* frame = nullptr;
  for (std::uint32_t axis : axes) {
    const auto it = axes_.find(axis);
    if (it == axes_.end()) continue;
    if (!per_period_) {
      const std::size_t n = it->second->stale(out_);
      if (n == 0) continue;
      ++writes.axes;
      writes.estimates.insert(writes.estimates.end(), out_.begin(),
                              out_.begin() + static_cast<std::ptrdiff_t>(n));
      continue;
    }
    const std::size_t n = it->second->stale(results_);
    if (n == 0) continue;
    ++writes.axes;
    if (frame == nullptr) {
      frame = &writes.frames.emplace_back();
      frame->estimators(estimate_frame_.estimators());
      frame->card(axes.front());
      frame->host_processing_ns(0);
    }
    for (std::size_t i = 0; i < n; ++i) {
      append_estimate(results_[i], it->second->frame_indices[i], *frame);
    }
    frame->source_sequence_number(results_[0].source_sequence_number);
    frame->sample_time_s(results_[0].sample_time_s);
    frame->source_publish_time_ns(results_[0].source_publish_time_ns);
  }
}

void EstimatorHost::write_stale(StaleWrites& writes) {
  if (writes.axes == 0) return;
  std::uint64_t written = 0, failed = 0, refused = 0;
  std::unique_lock<std::mutex> writing(write_mutex_);
  for (msg::Estimate& e : writes.estimates) {
    if (write_sample(
            writer_, loans_, e, [&](msg::Estimate& sample) { sample = e; }, &refused)) {
      ++written;
    } else {
      ++failed;
    }
  }
  for (msg::EstimateFrame& frame : writes.frames) {
    if (writer_->write(&frame)) {
      written += frame.estimates().size();
    } else {
      ++failed;
    }
  }
  writing.unlock();
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.stale_axes += writes.axes;
  stats_.stale_estimates += written;
  stats_.write_failures += failed;
  stats_.loans_refused += refused;
}

void EstimatorHost::on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (s.not_alive_count_change > 0) {
    stats_.writers_lost += static_cast<std::uint64_t>(s.not_alive_count_change);
  }
}

void EstimatorHost::write_estimates(std::size_t n, std::uint64_t& written) {
  const std::lock_guard<std::mutex> writing(write_mutex_);
  for (std::size_t i = 0; i < n; ++i) {
    // With a loan the estimate (112 B) goes straight into the shared sample: the pipeline
    // fills out_ for all estimators at once, so it is not built there in the first place.
    if (write_sample(
            writer_, loans_, out_[i], [&](msg::Estimate& e) { e = out_[i]; },
            &stats_.loans_refused)) {
      ++written;
    } else {
      ++stats_.write_failures;
    }
  }
}

void EstimatorHost::handle(const WireBatch& batch, const dds::InstanceHandle_t& writer,
                           long long take_start_ns, long long taken_ns) {
  AxisPipeline& axis_pipeline = pipeline(batch.axis);
  if (note_writer(batch.axis, writer.value, taken_ns, axis_pipeline.writers)) {
    ++stats_.axes_with_two_cards;
  }
  const std::size_t n = axis_pipeline.process(batch, stats_, out_, taken_ns);
  // Checks, decoding and every estimator of the batch; the writes are not included.
  const long long processed_ns = steady_now_ns();
  const long long processing_ns = processed_ns - taken_ns;
  for (std::size_t i = 0; i < n; ++i) out_[i].host_processing_ns(processing_ns);
  write_estimates(n, stats_.estimates);
  if (probe_ != nullptr) {
    probe_->on_sample({batch.sequence_number, batch.publish_time_ns, take_start_ns, taken_ns,
                       processed_ns, steady_now_ns(), 1, n});
  }
}

void EstimatorHost::handle_frame(const msg::EncoderEventFrame& frame,
                                 const dds::InstanceHandle_t& writer, long long take_start_ns,
                                 long long taken_ns) {
  msg::EstimateFrame& out = estimate_frame_;
  out.estimates().clear();  // keeps its capacity
  auto cached = frame_pipelines_.find(frame.card());
  if (cached == frame_pipelines_.end()) {
    // A writer inventing card ids must not grow this without bound: it is only a cache.
    if (frame_pipelines_.size() >= kMaxCachedCards) frame_pipelines_.clear();
    cached = frame_pipelines_.emplace(frame.card(), std::vector<AxisPipeline*>{}).first;
  }
  std::vector<AxisPipeline*>& in_order = cached->second;
  if (in_order.size() != frame.axes().size()) in_order.assign(frame.axes().size(), nullptr);
  for (std::size_t a = 0; a < frame.axes().size(); ++a) {
    const msg::AxisEvents& axis = frame.axes()[a];
    if (in_order[a] == nullptr || in_order[a]->axis() != axis.axis()) {
      in_order[a] = &pipeline(axis.axis());
    }
    AxisPipeline& axis_pipeline = *in_order[a];
    if (note_writer(axis.axis(), writer.value, taken_ns, axis_pipeline.writers)) {
      ++stats_.axes_with_two_cards;
    }
    // One time for the whole frame: when it was taken (its axes' ages differ by nothing else).
    const std::size_t n =
        axis_pipeline.process(wire_batch(frame, axis), stats_, results_, taken_ns);
    for (std::size_t i = 0; i < n; ++i) {
      append_estimate(results_[i], axis_pipeline.frame_indices[i], out);
    }
  }
  const long long processed_ns = steady_now_ns();
  const std::size_t n = out.estimates().size();
  if (n > 0) {  // nothing when every axis was a repeat
    out.card(frame.card());
    out.source_sequence_number(frame.sequence_number());
    out.sample_time_s(positive(frame.rate_hz())
                          ? static_cast<double>(frame.sequence_number()) / frame.rate_hz()
                          : 0.0);
    out.source_publish_time_ns(frame.publish_time_ns());
    out.host_processing_ns(processed_ns - taken_ns);
    const std::lock_guard<std::mutex> writing(write_mutex_);
    if (writer_->write(&out)) {
      stats_.estimates += n;
    } else {
      ++stats_.write_failures;
    }
  }
  if (probe_ != nullptr) {
    probe_->on_sample({frame.sequence_number(), frame.publish_time_ns(), take_start_ns, taken_ns,
                       processed_ns, steady_now_ns(), frame.axes().size(), n});
  }
}

HostStats EstimatorHost::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

bool EstimatorHost::wait_for_estimate_readers(int count, double timeout_s) const {
  return wait_for_matches(writer_, count, timeout_s);
}

void EstimatorHost::flush(double timeout_s) const {
  const double whole = std::floor(timeout_s);
  writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
      static_cast<int32_t>(whole), static_cast<uint32_t>((timeout_s - whole) * 1e9)));
}

bool EstimatorHost::wait_for_writers(int count, double timeout_s) const {
  return wait_for_matches(reader_, count, timeout_s);
}

}  // namespace edgestamp
