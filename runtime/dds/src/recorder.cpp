// Recorder: the events and ground-truth readers of `edgestamp record`, both layouts.
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <thread>

#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/recorder.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

Recorder::Recorder(const RuntimeConfig& config, DdsContext& dds, RecordOptions options)
    : per_period_(config.dds.per_period()), writer_(std::move(options)) {
  truth_reader_ =
      dds.create_reader(per_period_ ? TopicKind::kTruthFrames : TopicKind::kTruth, this);
  events_reader_ =
      dds.create_reader(per_period_ ? TopicKind::kEventFrames : TopicKind::kEvents, this);
}

Recorder::~Recorder() {
  // The listener must not run while this object goes away.
  if (events_reader_ != nullptr) events_reader_->set_listener(nullptr);
  if (truth_reader_ != nullptr) truth_reader_->set_listener(nullptr);
  const std::lock_guard<std::mutex> lock(mutex_);
}

void Recorder::on_data_available(dds::DataReader* reader) {
  const std::lock_guard<std::mutex> lock(mutex_);
  // Nothing may leave a listener (Fast DDS would terminate): a file that cannot be created
  // ends the recording, reported by the next flush.
  if (!failure_.empty()) return;
  try {
    if (reader == truth_reader_) {
      per_period_ ? take_truth_frames(reader) : take_truth(reader);
    } else {
      per_period_ ? take_frames(reader) : take_batches(reader);
    }
  } catch (const std::exception& e) {
    if (failure_.empty()) failure_ = e.what();
  }
}

void Recorder::take_batches(dds::DataReader* reader) {
  msg::EncoderEventBatch batch;
  dds::SampleInfo info;
  while (reader->take_next_sample(&batch, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) writer_.add_batch(wire_batch(batch));
  }
}

void Recorder::take_frames(dds::DataReader* reader) {
  dds::SampleInfo info;
  while (reader->take_next_sample(&frame_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    for (const msg::AxisEvents& axis : frame_.axes()) writer_.add_batch(wire_batch(frame_, axis));
  }
}

void Recorder::take_truth(dds::DataReader* reader) {
  msg::GroundTruth truth;
  dds::SampleInfo info;
  while (reader->take_next_sample(&truth, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    writer_.add_truth(truth.axis(), truth.sequence_number(),
                      {truth.position(), truth.velocity(), truth.acceleration()});
  }
}

void Recorder::take_truth_frames(dds::DataReader* reader) {
  dds::SampleInfo info;
  while (reader->take_next_sample(&truth_frame_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    for (const msg::AxisTruth& t : truth_frame_.axes()) {
      writer_.add_truth(t.axis(), truth_frame_.sequence_number(),
                        {t.position(), t.velocity(), t.acceleration()});
    }
  }
}

void Recorder::flush(bool complete) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!failure_.empty()) throw Error(failure_);
  try {
    writer_.flush(complete);
  } catch (const Error& e) {
    failure_ = e.what();
    throw;
  }
}

bool Recorder::failed() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return !failure_.empty();
}

bool Recorder::wait_for_writers(int count, double timeout_s) const {
  return wait_for_matches(events_reader_, count, timeout_s);
}

void Recorder::wait_for_truth(double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    bool lagging = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [id, a] : writer_.axes()) {
        if (a.truth_seen == 0) continue;  // no truth published for this axis
        for (const RecordedSegment& s : a.segments) {
          lagging = lagging || (!s.truth_closed && s.truth_rows > 0 && s.truth_rows < s.samples);
        }
      }
    }
    if (!lagging || std::chrono::steady_clock::now() >= until) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::map<std::uint32_t, RecordedAxis> Recorder::axes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return writer_.axes();
}

}  // namespace edgestamp
