// A DDS control stack consuming edgestamp estimates: subscribe to `<prefix>estimates` with
// plain Fast DDS and run one step of a position loop (position_loop.hpp) per estimate of one
// axis and estimator, driving a simulated motor that must follow the encoder's load.
//
//   controller --domain 42 --axis 0 --estimator ts_skip3 --seconds 8   (options.hpp)
//
// Exit status 0 when estimates were used and the RMS tracking error is below --max-rms [rad].
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "edgestamp/core/host_status.hpp"  // bits 16..: the estimator host's (constants only)
#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "edgestamp/plugin_abi.h"  // EDGESTAMP_STATUS_*: bits 0..15, the estimator's
#include "options.hpp"
#include "position_loop.hpp"

// Not `dds`: Fast DDS 2.9 declares a global ::dds namespace (ISO C++ API forward declarations).
namespace fdds = eprosima::fastdds::dds;

namespace {

// dds.naming ros2: the estimates of ROS 2's edgestamp_msgs/msg/Estimate, keyless as ROS 2
// messages are (a keyed reader never matches a keyless writer), on topic rt/<prefix>estimates.
class Ros2Estimate final : public edgestamp::msg::EstimatePubSubType {
 public:
  Ros2Estimate() {
    setName("edgestamp_msgs::msg::dds_::Estimate_");
    m_isGetKeyDefined = false;
  }
};

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }  // async-signal-safe: one store

long long steady_ns() {  // the clock the card stamps publish_time_ns with (same machine)
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Fast DDS calls the listener from its receive thread (data) and its event thread (deadline,
// liveliness), so all state sits behind one mutex. No callback blocks for long.
class ControlLoop : public fdds::DataReaderListener {
 public:
  explicit ControlLoop(const controller::Options& o) : options_(o) {}

  void on_data_available(fdds::DataReader* reader) override {
    edgestamp::msg::Estimate e;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&e, &info) == ReturnCode_t::RETCODE_OK) {
      // One topic carries every axis x estimator, each its own instance (keyed).
      if (!info.valid_data || e.axis() != options_.axis ||
          std::strncmp(e.estimator().data(), options_.estimator.c_str(), e.estimator().size()))
        continue;
      std::lock_guard<std::mutex> lock(mutex_);
      instance_ = info.instance_handle;
      misses_ += misses_pending_;  // misses followed by an estimate: it came late
      misses_pending_ = 0;
      step(e, steady_ns());
    }
  }

  // The deadline is per instance: count the misses of the one this loop depends on only.
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.last_instance_handle == instance_) ++misses_pending_;
  }

  // The host stopped asserting liveliness (crashed, hung): a real drive would stop the motor
  // here. Fast DDS 2.9 renews all automatic writers on any participant's assertion, so while
  // the card runs a dead host shows only when its participant lease (20 s) ends: the deadline
  // is the fast alarm.
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.not_alive_count_change > 0) ++liveliness_lost_;
    std::fprintf(stderr, "controller: estimates writers alive %d, not alive %d\n", s.alive_count,
                 s.not_alive_count);
  }

  // A host offering a longer deadline or lease than requested here never matches; say why.
  void on_requested_incompatible_qos(fdds::DataReader*,
                                     const fdds::RequestedIncompatibleQosStatus& s) override {
    std::fprintf(stderr, "controller: incompatible QoS with an estimates writer (policy %u)\n",
                 static_cast<unsigned>(s.last_policy_id));
  }

  // After the entities are deleted: no callback runs any more.
  bool report() const {
    const auto n = static_cast<double>(std::max(used_, 1ull));
    const double rms = std::sqrt(sum_sq_error_ / n);
    std::printf(
        "axis %u, estimator %s\n"
        "  estimates received       %llu\n"
        "  not valid (skipped)      %llu\n"
        "  with host bits (>= 16)   %llu\n"
        "  sample periods missing   %llu\n"
        "  deadline misses          %llu (and %llu after the last estimate)\n"
        "  arrival gaps > deadline  %llu\n"
        "  liveliness lost          %d\n"
        "  latency card -> here     %.0f us mean, %.0f us max\n"
        "  RMS tracking error       %.3e rad over %llu control updates\n"
        "  torque RMS / peak        %.3e / %.3e N m\n",
        options_.axis, options_.estimator.c_str(), received_, not_valid_, host_flagged_,
        periods_missing_, misses_, misses_pending_, late_, liveliness_lost_,
        latency_sum_us_ / static_cast<double>(std::max(received_, 1ull)), latency_max_us_, rms,
        used_, std::sqrt(sum_sq_torque_ / n), peak_torque_);
    return used_ > 0 && rms < options_.max_rms;
  }

 private:
  // One controller period: advance the motor to this estimate's sample instant with the torque
  // of the last update, then compute the new torque from the new tracking error.
  void step(const edgestamp::msg::Estimate& e, long long now_ns) {
    ++received_;
    const double latency_us = static_cast<double>(now_ns - e.source_publish_time_ns()) / 1e3;
    latency_sum_us_ += latency_us;
    latency_max_us_ = std::max(latency_max_us_, latency_us);
    // Fast DDS 2.9 rounds the time left to a deadline down to whole milliseconds, so with a
    // 2 ms deadline it also reports estimates 1-2 ms apart. This is the plain measurement.
    if (received_ > 1 && now_ns - last_arrival_ns_ > 2e9 / options_.rate_hz) ++late_;
    last_arrival_ns_ = now_ns;
    if ((e.status() & 0xFFFF0000u) != 0) note_host_bits(e);
    const bool valid = (e.status() & EDGESTAMP_STATUS_VALID) != 0;
    if (!valid) ++not_valid_;

    if (started_ && e.source_sequence_number() < last_sequence_) started_ = false;  // new card
    if (!started_) {
      // Take over a motor already moving with the load once the estimator has warmed up (its
      // first estimates are valid but rough): the RMS is the steady tracking, no start-up.
      if (!valid || (e.status() & EDGESTAMP_STATUS_WARMING_UP) != 0) return;
      motor_.position = e.position();
      motor_.velocity = e.velocity();
      started_ = true;
    } else {
      if (e.source_sequence_number() == last_sequence_) return;  // a duplicate
      // The motor runs on the card's sample clock, not on arrival times: DDS latency delays
      // an update, it does not stretch the physics. A gap is periods on the old torque.
      const auto periods = e.source_sequence_number() - last_sequence_;
      periods_missing_ += periods - 1;
      const double dt = (e.sample_time_s() - last_time_s_) / static_cast<double>(periods);
      for (auto k = periods; k > 0; --k) motor_.step(torque_, dt);
    }
    last_sequence_ = e.source_sequence_number();
    last_time_s_ = e.sample_time_s();
    if (!valid) return;  // not to be used: skip the update, the drive holds its torque

    const controller::Reference ref{e.position(), e.velocity(), e.acceleration()};
    const double error = ref.position - motor_.position;
    torque_ = controller::torque_for(motor_, gains_, ref);
    ++used_;
    sum_sq_error_ += error * error;
    sum_sq_torque_ += torque_ * torque_;
    peak_torque_ = std::max(peak_torque_, std::abs(torque_));
  }

  // Host bits tell what happened upstream of the estimator: batches lost (SEQUENCE_GAP), the
  // estimators restarted (AXIS_RESET), a batch refused and the values held (INVALID_BATCH).
  void note_host_bits(const edgestamp::msg::Estimate& e) {
    namespace st = edgestamp::status;
    if (++host_flagged_ > 10) return;  // the report has the count; log the first few
    const std::uint32_t s = e.status();
    std::fprintf(stderr, "controller: sample %llu status 0x%08x%s%s%s%s\n",
                 static_cast<unsigned long long>(e.source_sequence_number()), s,
                 (s & st::kSequenceGap) ? " SEQUENCE_GAP" : "",
                 (s & st::kAxisReset) ? " AXIS_RESET" : "",
                 (s & st::kInvalidBatch) ? " INVALID_BATCH" : "", (s & st::kStale) ? " STALE" : "");
  }

  const controller::Options options_;
  controller::Motor motor_;  // J = 1e-4 kg m^2, b = 1e-3 N m s/rad
  const controller::Gains gains_ = controller::gains_for(motor_, 20.0);  // poles at 20 Hz
  std::mutex mutex_;
  fdds::InstanceHandle_t instance_;  // of (axis, estimator), from its first sample on
  bool started_ = false;
  unsigned long long last_sequence_ = 0, received_ = 0, not_valid_ = 0, host_flagged_ = 0,
                     periods_missing_ = 0, used_ = 0, misses_ = 0, misses_pending_ = 0, late_ = 0;
  long long last_arrival_ns_ = 0;
  int liveliness_lost_ = 0;
  double last_time_s_ = 0.0, torque_ = 0.0, sum_sq_error_ = 0.0, sum_sq_torque_ = 0.0,
         peak_torque_ = 0.0, latency_sum_us_ = 0.0, latency_max_us_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  controller::Options options;
  if (!controller::parse(argc, argv, options)) {
    std::fputs(controller::kUsage, stderr);
    return 2;
  }
  std::signal(SIGINT, on_signal);  // stop the wait below; the entities are deleted cleanly
  std::signal(SIGTERM, on_signal);

  ControlLoop loop(options);  // first: it outlives every entity that calls it
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  pqos.name("controller_example");
  // Shared memory only, as the edgestamp nodes use it: same host, no UDP, no multicast.
  pqos.transport().use_builtin_transports = false;
  pqos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  fdds::DomainParticipant* participant = factory->create_participant(options.domain, pqos);
  if (participant == nullptr) {
    std::fprintf(stderr, "controller: Fast DDS refused a participant on domain %d\n",
                 options.domain);
    return 1;
  }

  fdds::TypeSupport type(options.ros2 ? new Ros2Estimate()
                                      : new edgestamp::msg::EstimatePubSubType());
  type.register_type(participant);
  const std::string topic_name = (options.ros2 ? "rt/" : "") + options.prefix + "estimates";
  fdds::Topic* topic =
      participant->create_topic(topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  // The runtime's QoS. Reliable keep-last 16: a lost sample is resent while it is recent, and
  // a slow reader never blocks the host. Volatile: no stale estimates from before the start.
  fdds::DataReaderQos rqos = subscriber->get_default_datareader_qos();
  rqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rqos.history().depth = 16;
  rqos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // Fast DDS's default of 10 instances would refuse the 11th axis x estimator.
  rqos.resource_limits().max_instances = 256;
  rqos.resource_limits().max_samples_per_instance = 16;
  rqos.resource_limits().max_samples = 256 * 16;
  // Late = two periods without an estimate. Requested must be >= the host's offered deadline
  // and lease, or the two never match.
  rqos.deadline().period = eprosima::fastrtps::Duration_t(2.0 / options.rate_hz);
  rqos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  rqos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0.5);
  fdds::DataReader* reader =
      topic && subscriber ? subscriber->create_datareader(topic, rqos, &loop) : nullptr;

  if (reader != nullptr) {
    std::fprintf(stderr, "controller: domain %d, topic %s, axis %u, estimator %s\n", options.domain,
                 topic_name.c_str(), options.axis, options.estimator.c_str());
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(options.seconds);
    while (!g_stop.load() && (options.seconds <= 0.0 || std::chrono::steady_clock::now() < until))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } else {
    std::fprintf(stderr, "controller: Fast DDS refused the topic, subscriber or reader\n");
  }

  // Delete every entity: the shared-memory segments in /dev/shm go with them.
  if (reader != nullptr) reader->set_listener(nullptr);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return reader != nullptr && loop.report() ? 0 : 1;
}
