#include "edgestamp/dds/dds_context.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>

#include "edgestamp/core/error.hpp"
#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "guarded_type.hpp"
#include "ros2_names.hpp"
#include "shm_zombies.hpp"

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

namespace {

// Instances per topic: axes on the events topic, axes x estimators on the estimates topic.
constexpr int32_t kMaxInstances = 4096;
// Participant ids a UDP peer entry reaches. Fast DDS numbers a process's participants
// without reusing ids, so a process that creates many (the latency benchmark: 3 per path and
// transport) needs more than the handful a plant's nodes use.
constexpr std::uint32_t kPeerParticipants = 32;
// Frames: instances are card nodes, not axes; shared-memory segment of a participant.
constexpr int32_t kMaxFrameInstances = 64;
constexpr std::uint32_t kFrameSegmentBytes = 8u << 20;

// Fast DDS 2.9 refuses data-sharing for keyed types (check_datasharing_compatible: "Data
// sharing cannot be used with keyed data types"), so zero_copy registers the same types, same
// names and layout, without their key. Nothing in edgestamp reads instance handles then.
template <typename Generated>
class Keyless final : public Guarded<Generated> {
 public:
  Keyless() { this->m_isGetKeyDefined = false; }
};

// naming ros2 registers them keyless too (ROS 2 messages have no key), under the type names
// of ros2/edgestamp_msgs: the same generated serialization, so the same CDR bytes on the wire.
template <typename Generated>
eprosima::fastdds::dds::TopicDataType* type_support(const DdsSettings& s, TopicKind topic) {
  eprosima::fastdds::dds::TopicDataType* type =
      s.keyless() ? static_cast<eprosima::fastdds::dds::TopicDataType*>(new Keyless<Generated>())
                  : new Guarded<Generated>();
  if (s.ros2()) type->setName(ros2_type_name(topic));
  return type;
}

eprosima::fastrtps::Duration_t duration_of(double seconds) {
  if (!(seconds > 0.0) || !std::isfinite(seconds)) return eprosima::fastrtps::c_TimeInfinite;
  const double whole = std::floor(seconds);
  return eprosima::fastrtps::Duration_t(
      static_cast<int32_t>(whole), static_cast<uint32_t>(std::llround((seconds - whole) * 1e9)));
}

void configure_transports(const DdsSettings& s, dds::DomainParticipantQos& qos) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  if (s.transport == Transport::kXml) return;  // the XML profile says
  qos.transport().use_builtin_transports = false;
  if (s.transport == Transport::kUdp) {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    for (const std::string& address : s.interfaces) udp->interfaceWhiteList.push_back(address);
    qos.transport().user_transports.push_back(udp);
    // Discovery by unicast initial peers: loopback and many plant networks have no multicast.
    // Each peer is tried at the well-known metatraffic unicast ports (RTPS 9.6.1.1:
    // 7400 + 250 domain + 10 + 2 participant id) of the first kPeerParticipants ids.
    for (const std::string& address : s.peers) {
      for (std::uint32_t id = 0; id < kPeerParticipants; ++id) {
        eprosima::fastrtps::rtps::Locator_t peer;
        eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, address);
        peer.port = 7400 + 250 * static_cast<std::uint32_t>(s.domain_id) + 10 + 2 * id;
        qos.wire_protocol().builtin.initialPeersList.push_back(peer);
      }
    }
  } else {
    auto shm = std::make_shared<SharedMemTransportDescriptor>();
    // A frame of 256 axes is ~80 kB; the default 512 kB segment holds only a few in flight
    // and Fast DDS drops a sample that finds the segment full.
    if (s.per_period()) shm->segment_size(kFrameSegmentBytes);
    qos.transport().user_transports.push_back(shm);
  }
}

void set_intraprocess(Transport transport) {
  // Same-process endpoints bypass the transport unless told otherwise; `run` with shm or
  // udp must really use them, so intraprocess delivery is on only when asked for.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = transport == Transport::kIntraprocess
                                      ? eprosima::fastrtps::INTRAPROCESS_FULL
                                      : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
}

void apply_writer_timing(dds::DataWriterQos& qos) {
  // Fast DDS's 3 s heartbeat makes a repair, and a writer's wait for acknowledgments at
  // shutdown, take seconds; 100 ms keeps both short at negligible traffic.
  qos.reliable_writer_qos().times.heartbeatPeriod = duration_of(0.1);
}

template <typename Qos>
void apply_sharing(bool zero_copy, Qos& qos) {
  // on() rather than automatic(): a configuration that cannot share fails at creation instead
  // of silently copying. Fast DDS 2.9 ignores the directory (boost's default, /dev/shm) and
  // derives the sharing domain from the host, so readers elsewhere still get the transport.
  // Off otherwise, which keyed types get anyway; said here so that zero_copy is the switch.
  if (zero_copy) {
    qos.data_sharing().on("");
  } else {
    qos.data_sharing().off();
  }
}

// Fast DDS 2.9's deadline timer counts whole milliseconds and truncates: 0.5 ms (2 periods
// at 4 kHz) became 0, a timer firing without pause that ate a core and flagged every axis
// STALE. Rounded up to whole milliseconds instead: at most 1 ms later than asked.
double deadline_s(double periods, double rate_hz) {
  const double seconds = periods / rate_hz;
  if (!(seconds > 0.0) || !std::isfinite(seconds)) return seconds;
  return std::ceil(seconds * 1e3 - 1e-9) / 1e3;
}

bool is_frame(TopicKind topic) { return static_cast<std::size_t>(topic) >= 3; }

template <typename Qos>
void apply(const TopicQos& t, double rate_hz, bool frame, bool intraprocess, Qos& qos) {
  qos.reliability().kind =
      t.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = t.depth;
  // Fast DDS's defaults (400 samples, 10 instances) would silently cap the history below
  // `depth` and refuse an 11th axis-estimator instance.
  const int32_t instances = frame ? kMaxFrameInstances : kMaxInstances;
  qos.resource_limits().max_instances = instances;
  qos.resource_limits().max_samples_per_instance = t.depth;
  qos.resource_limits().max_samples = instances * t.depth;
  if (frame) {
    // A frame's bound (1024 axes x 64 events) is ~1 MB: preallocating that per history slot
    // would take ~100 MB per endpoint. Payloads grow to what is sent, then are reused.
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.deadline().period = duration_of(deadline_s(t.deadline_periods, rate_hz));
  // Intraprocess: every participant lives in this one process, so liveliness tells nothing,
  // and Fast DDS 2.9 can deadlock when two participants' automatic liveliness assertions are
  // delivered to each other intraprocess (each WLP holds its lock while delivering to the
  // other's; seen as a hang in a DataWriter's destructor). No lease, no assertions.
  const double lease_s = intraprocess ? 0.0 : t.lease_s;
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = duration_of(lease_s);
  if (lease_s <= 0.0) return;
  qos.liveliness().announcement_period = duration_of(lease_s / 3.0);
  // Writers assert their liveliness by writing (the card every period, the host for every
  // batch; an idle host asserts it explicitly: EstimatorHost::watch). AUTOMATIC would be
  // wrong on Fast DDS 2.9: any participant's automatic assertion renews every AUTOMATIC
  // writer a reader knows, a killed node's too (eProsima/Fast-DDS#4373, fixed after 2.9.1),
  // so a dead host stayed alive for the 20 s participant lease while its card ran. Readers
  // keep requesting AUTOMATIC, the weakest kind, so that they match any writer's.
  // A best-effort writer has no heartbeat to carry a manual assertion (Fast DDS 2.9 logs
  // "Could not assert liveliness" at every write): AUTOMATIC there, with the caveat above;
  // the host's own watchdog (stale_after_periods) still flags a silent card.
  if constexpr (std::is_same_v<Qos, dds::DataWriterQos>) {
    if (t.reliable) qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  }
}

}  // namespace

OwnShmFiles remove_own_shm_files() { return remove_own_shm_files("/dev/shm", "/proc"); }

long long steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {

template <typename Entity, typename Status>
bool poll_matches(Entity* entity, int count, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (Status status;; std::this_thread::sleep_for(std::chrono::milliseconds(10))) {
    if constexpr (std::is_same_v<Status, dds::PublicationMatchedStatus>) {
      entity->get_publication_matched_status(status);
    } else {
      entity->get_subscription_matched_status(status);
    }
    if (status.current_count >= count) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
  }
}

}  // namespace

bool wait_for_matches(dds::DataWriter* writer, int count, double timeout_s) {
  return poll_matches<dds::DataWriter, dds::PublicationMatchedStatus>(writer, count, timeout_s);
}

bool wait_for_matches(dds::DataReader* reader, int count, double timeout_s) {
  return poll_matches<dds::DataReader, dds::SubscriptionMatchedStatus>(reader, count, timeout_s);
}

namespace {

// Once per process, before its first shm participant: the data segments killed nodes left
// in /dev/shm (docs/reliability.md, "shared memory").
void clean_shm_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    const ShmZombies removed = remove_shm_zombies();
    if (removed.segments > 0) {
      std::fprintf(stderr,
                   "edgestamp: removed %zu shared-memory segments that killed Fast DDS "
                   "processes left in /dev/shm\n",
                   removed.segments);
    }
  });
}

// Participants of this process, and of others starting at the same moment, may find the same
// id free: a participant whose ports another one already listens on is refused, and the next
// free id is tried. Serialized within the process so that its own participants never race.
dds::DomainParticipant* create_shm_participant(dds::DomainParticipantFactory* factory,
                                               int domain_id, dds::DomainParticipantQos qos) {
  static std::mutex creating;
  std::lock_guard<std::mutex> lock(creating);
  constexpr int kAttempts = 8;
  for (int attempt = 0, id = 0; attempt < kAttempts; ++attempt, ++id) {
    id = unused_shm_participant_id(domain_id, id);
    if (id < 0) break;
    qos.wire_protocol().participant_id = id;
    dds::DomainParticipant* participant =
        factory->create_participant(static_cast<dds::DomainId_t>(domain_id), qos);
    if (participant != nullptr) return participant;
  }
  // No free id found (120 used or dead on this domain): Fast DDS's own choice.
  qos.wire_protocol().participant_id = -1;
  return factory->create_participant(static_cast<dds::DomainId_t>(domain_id), qos);
}

}  // namespace

DdsContext::DdsContext(const DdsSettings& settings, const std::string& participant_name,
                       double rate_hz)
    : settings_(settings), rate_hz_(rate_hz) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (!settings_.profiles_file.empty() &&
      factory->load_XML_profiles_file(settings_.profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw Error(settings_.profiles_file + ": Fast DDS could not load this XML profiles file");
  }
  // Fast DDS 2.9 applies the default participant profile (is_default_profile, from
  // profiles_file or FASTRTPS_DEFAULT_PROFILES_FILE) to the default QoS only here: without
  // it a discovery-server client profile is silently ignored. It acts once per process.
  factory->load_profiles();
  set_intraprocess(settings_.transport);
  if (settings_.transport == Transport::kSharedMemory) clean_shm_once();

  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(participant_name);
  configure_transports(settings_, qos);
  participant_ =
      settings_.transport == Transport::kSharedMemory
          ? create_shm_participant(factory, settings_.domain_id, qos)
          : factory->create_participant(static_cast<dds::DomainId_t>(settings_.domain_id), qos);
  if (participant_ == nullptr) {
    // A run-time failure (exit 1): the settings were checked when they were read.
    throw RuntimeFailure("Fast DDS refused a participant on domain " +
                         std::to_string(settings_.domain_id) + " with transport " +
                         transport_name(settings_.transport));
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw RuntimeFailure("Fast DDS refused a publisher or subscriber");
  }

  // Frames are keyless only with ros2 (zero_copy needs per_axis: DdsSettings refuses both).
  types_[0].reset(type_support<msg::EncoderEventBatchPubSubType>(settings_, TopicKind::kEvents));
  types_[1].reset(type_support<msg::EstimatePubSubType>(settings_, TopicKind::kEstimates));
  types_[2].reset(type_support<msg::GroundTruthPubSubType>(settings_, TopicKind::kTruth));
  types_[3].reset(
      type_support<msg::EncoderEventFramePubSubType>(settings_, TopicKind::kEventFrames));
  types_[4].reset(
      type_support<msg::EstimateFramePubSubType>(settings_, TopicKind::kEstimateFrames));
  types_[5].reset(
      type_support<msg::GroundTruthFramePubSubType>(settings_, TopicKind::kTruthFrames));
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    types_[i].register_type(participant_);
    const std::string name = topic_name(settings_, static_cast<TopicKind>(i));
    topics_[i] =
        participant_->create_topic(name, types_[i].get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topics_[i] == nullptr) throw RuntimeFailure("Fast DDS refused the topic '" + name + "'");
  }
}

DdsContext::~DdsContext() {
  if (participant_ == nullptr) return;
  // Fast DDS 2.9.1 can hang deleting a reliable writer that a reader has not acknowledged
  // (issue 14: SIGTERM to a 1024-axis node, 40 s to minutes after its statistics, 1 in 4
  // runs). ~StatefulWriter releases the history's samples one by one (deinit), which resets
  // each one's sequence number to 0 while it stays in the history, and only then stops the
  // periodic heartbeat. A heartbeat in between (every 100 ms here, apply_writer_timing)
  // finds an unacknowledged reader and sends GAPs for the "holes" between the history's
  // sequence numbers, now 0, 0, ..., N: a loop of 2^64 steps holding the writer's mutex,
  // which deinit waits for (seen in gdb: RTPSGapBuilder::add in
  // add_gaps_for_holes_in_history_ against RTPSWriter::release_change). No reader, no
  // heartbeat: moving the publisher to a partition no reader has unmatches every reader at
  // once (EDP::pairingWriter, in this call), before any writer is deleted.
  dds::PublisherQos stopping = publisher_->get_qos();
  stopping.partition().clear();
  stopping.partition().push_back("edgestamp: stopping");
  publisher_->set_qos(stopping);
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string DdsContext::sharing_hint() const {
  return settings_.zero_copy ? " (dds.zero_copy: data-sharing needs bounded keyless types)" : "";
}

const TopicQos& DdsContext::qos_of(TopicKind topic) const {
  const bool estimates = topic == TopicKind::kEstimates || topic == TopicKind::kEstimateFrames;
  return estimates ? settings_.estimates : settings_.events;
}

dds::DataWriter* DdsContext::create_writer(TopicKind topic, dds::DataWriterListener* listener) {
  dds::DataWriterQos qos = publisher_->get_default_datawriter_qos();
  apply(qos_of(topic), rate_hz_, is_frame(topic), settings_.transport == Transport::kIntraprocess,
        qos);
  apply_writer_timing(qos);
  apply_sharing(settings_.zero_copy, qos);
  dds::DataWriter* writer =
      publisher_->create_datawriter(topics_[static_cast<std::size_t>(topic)], qos, listener);
  if (writer == nullptr) {
    throw RuntimeFailure(std::string("Fast DDS refused a writer on ") +
                         topics_[static_cast<std::size_t>(topic)]->get_name() + sharing_hint());
  }
  return writer;
}

dds::DataReader* DdsContext::create_reader(TopicKind topic, dds::DataReaderListener* listener,
                                           bool data_on_listener) {
  dds::DataReaderQos qos = subscriber_->get_default_datareader_qos();
  apply(qos_of(topic), rate_hz_, is_frame(topic), settings_.transport == Transport::kIntraprocess,
        qos);
  apply_sharing(settings_.zero_copy, qos);
  // Without data_on_listener the reader's status condition reports data_available to a
  // waitset (ReaderThread) instead, and the listener gets every other status.
  const dds::StatusMask mask = data_on_listener
                                   ? dds::StatusMask::all()
                                   : dds::StatusMask::all() >> dds::StatusMask::data_available();
  dds::DataReader* reader =
      subscriber_->create_datareader(topics_[static_cast<std::size_t>(topic)], qos, listener, mask);
  if (reader == nullptr) {
    throw RuntimeFailure(std::string("Fast DDS refused a reader on ") +
                         topics_[static_cast<std::size_t>(topic)]->get_name() + sharing_hint());
  }
  return reader;
}

}  // namespace edgestamp
