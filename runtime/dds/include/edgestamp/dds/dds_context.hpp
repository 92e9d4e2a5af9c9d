// One Fast DDS participant with edgestamp's three topics, the transports and QoS of the
// configuration, and the entities' lifetime: everything is deleted in the destructor, so a
// node that stops cleanly leaves nothing behind in /dev/shm.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <array>
#include <cstddef>
#include <string>

#include "edgestamp/config/dds_settings.hpp"

namespace edgestamp {

// The per-axis topics, and their per-period frames (dds.samples: per_period).
enum class TopicKind {
  kEvents = 0,
  kEstimates = 1,
  kTruth = 2,
  kEventFrames = 3,
  kEstimateFrames = 4,
  kTruthFrames = 5,
};
constexpr std::size_t kTopicKinds = 6;

class DdsContext {
 public:
  // rate_hz sets the deadline QoS (deadline_periods controller periods). Throws Error when
  // Fast DDS refuses an entity (the message names it).
  DdsContext(const DdsSettings& settings, const std::string& participant_name, double rate_hz);
  ~DdsContext();
  DdsContext(const DdsContext&) = delete;
  DdsContext& operator=(const DdsContext&) = delete;

  eprosima::fastdds::dds::DataWriter* create_writer(
      TopicKind topic, eprosima::fastdds::dds::DataWriterListener* listener = nullptr);
  // `data_on_listener` false: the listener gets every status but data_available, which a
  // ReaderThread waits for (dds.reader: waitset).
  eprosima::fastdds::dds::DataReader* create_reader(
      TopicKind topic, eprosima::fastdds::dds::DataReaderListener* listener,
      bool data_on_listener = true);

  const DdsSettings& settings() const { return settings_; }
  // Writers write loaned samples and readers take loans (settings.zero_copy).
  bool loans() const { return settings_.zero_copy; }

 private:
  const TopicQos& qos_of(TopicKind topic) const;
  std::string sharing_hint() const;

  DdsSettings settings_;
  double rate_hz_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::array<eprosima::fastdds::dds::TypeSupport, kTopicKinds> types_;
  std::array<eprosima::fastdds::dds::Topic*, kTopicKinds> topics_{};
};

// Writes one sample that `fill(T&)` builds. With `loan` it is built in place in the writer's
// own memory (with data-sharing the shared segment its readers map), so a plain type is
// neither copied nor serialized; otherwise in `scratch`, which write() serializes. A refused
// loan (every pooled sample still in use) falls back to the copy rather than drop the sample,
// and is counted in *loans_refused: a reader that never returns its loans shows there.
template <typename T, typename Fill>
bool write_sample(eprosima::fastdds::dds::DataWriter* writer, bool loan, T& scratch, Fill&& fill,
                  std::uint64_t* loans_refused = nullptr) {
  using eprosima::fastdds::dds::DataWriter;
  void* memory = nullptr;
  // Constructed: every byte of the shared sample is defined, never a stale batch's events.
  if (loan && writer->loan_sample(
                  memory, DataWriter::LoanInitializationKind::CONSTRUCTED_LOAN_INITIALIZATION) ==
                  ReturnCode_t::RETCODE_OK) {
    fill(*static_cast<T*>(memory));
    if (writer->write(memory)) return true;
    writer->discard_loan(memory);  // not published: a loan left out would shrink the pool
    return false;
  }
  if (loan && loans_refused != nullptr) ++*loans_refused;
  fill(scratch);
  return writer->write(&scratch);
}

// What remove_own_shm_files did.
struct OwnShmFiles {
  std::size_t removed = 0;  // files removed: data segments, port queues, their locks
  std::size_t kept = 0;     // port queues of ours that another process still has mapped
};

// This process's own Fast DDS files in /dev/shm, removed, for a process about to end without
// its participants' teardown (runtime/dds/src/shm_zombies.hpp has which, and why). Never
// throws; it closes the descriptors of the port locks it checks, so only for the end.
OwnShmFiles remove_own_shm_files();

// Nanoseconds of the steady clock: the time base of publish stamps and latencies.
long long steady_now_ns();

// Polls until `count` remote endpoints have matched, at most `timeout_s`. Discovery is
// two-sided: a reader that has not matched the writer yet misses what the writer sends
// meanwhile, so a node that must not lose its first samples waits on both sides.
bool wait_for_matches(eprosima::fastdds::dds::DataWriter* writer, int count, double timeout_s);
bool wait_for_matches(eprosima::fastdds::dds::DataReader* reader, int count, double timeout_s);

}  // namespace edgestamp
