// A DDS control stack consuming edgestamp estimates: subscribe to `<prefix>estimates` with
// plain Fast DDS, and run one step of a position loop (position_loop.hpp) per estimate of one
// axis and estimator, driving a simulated motor that must follow the encoder's load.
//
//   controller [--domain 42] [--axis 0] [--estimator ts_skip3] [--seconds 0 (until SIGINT)]
//              [--prefix edgestamp/] [--rate-hz 1000] [--max-rms 0.01]
//
// Exit status 0 when at least one estimate was used and the RMS tracking error is below
// --max-rms [rad]; 1 otherwise.
#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "edgestamp/plugin_abi.h"              // EDGESTAMP_STATUS_* (bits 0..15, the estimator's)
#include "edgestamp/runtime/host_status.hpp"   // bits 16.. the estimator host adds (constants only)
#include "position_loop.hpp"

// Not `dds`: Fast DDS 2.9 declares a global ::dds namespace (ISO C++ PSM forward declarations).
namespace fdds = eprosima::fastdds::dds;

namespace {

struct Options {
  int domain = 42;  // examples/demo.yaml
  unsigned axis = 0;
  std::string estimator = "ts_skip3";
  double seconds = 0.0;
  std::string prefix = "edgestamp/";
  double rate_hz = 1000.0;  // the card's sample rate: only the deadline depends on it
  double max_rms = 0.01;    // [rad]
};

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }  // async-signal-safe: one store

long long steady_ns() {  // the clock the card stamps publish_time_ns with (same machine)
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Fast DDS calls on_data_available from its receive thread and the deadline callback from its
// timer thread, so the whole state sits behind one mutex. A callback never blocks for long.
class Controller : public fdds::DataReaderListener {
 public:
  explicit Controller(const Options& o) : options_(o), gains_(controller::gains_for(motor_, 20.0)) {}

  void on_data_available(fdds::DataReader* reader) override {
    edgestamp::msg::Estimate e;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&e, &info) == ReturnCode_t::RETCODE_OK) {
      // The host publishes every axis x estimator as its own instance of the one topic.
      if (!info.valid_data || e.axis() != options_.axis ||
          std::strncmp(e.estimator().data(), options_.estimator.c_str(), e.estimator().size()) != 0)
        continue;
      std::lock_guard<std::mutex> lock(mutex_);
      instance_ = info.instance_handle;
      late_ += pending_misses_;  // a miss followed by data was a late estimate
      pending_misses_ = 0;
      step(e);
    }
  }

  // Deadline is per instance: count only the misses of the instance this loop depends on.
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.last_instance_handle == instance_) ++pending_misses_;
  }

  // The host's writer stopped asserting liveliness (crashed, hung, unplugged): a real drive
  // would stop the motor here rather than hold the last torque.
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change > 0) {
      ++liveliness_lost_;
      std::fprintf(stderr, "controller: estimates writer lost liveliness\n");
    } else if (s.alive_count_change > 0) {
      std::fprintf(stderr, "controller: estimates writer alive\n");
    }
  }

  // A host configured with a longer deadline or lease than ours never matches; say so.
  void on_requested_incompatible_qos(fdds::DataReader*,
                                     const fdds::RequestedIncompatibleQosStatus& s) override {
    std::fprintf(stderr, "controller: incompatible QoS with an estimates writer (policy id %u)\n",
                 static_cast<unsigned>(s.last_policy_id));
  }

  // Called once the entities are deleted: no callback can run any more.
  bool report() const {
    const double rms = used_ > 0 ? std::sqrt(sum_sq_error_ / static_cast<double>(used_)) : 0.0;
    const double rms_torque = used_ > 0 ? std::sqrt(sum_sq_torque_ / static_cast<double>(used_)) : 0.0;
    std::printf("axis %u, estimator %s\n", options_.axis, options_.estimator.c_str());
    std::printf("  estimates received     %llu\n", received_);
    std::printf("  not valid (skipped)    %llu\n", not_valid_);
    std::printf("  with host bits >= 16   %llu\n", host_flagged_);
    std::printf("  periods without one    %llu\n", gaps_);
    std::printf("  deadline misses        %llu late, %llu after the last estimate\n", late_,
                pending_misses_);
    std::printf("  liveliness lost        %d\n", liveliness_lost_);
    std::printf("  latency card->here     %.0f us mean, %.0f us max\n",
                received_ > 0 ? latency_sum_us_ / static_cast<double>(received_) : 0.0, latency_max_us_);
    std::printf("  RMS tracking error     %.3e rad (over %llu control updates)\n", rms, used_);
    std::printf("  RMS / peak torque      %.3e / %.3e N m\n", rms_torque, peak_torque_);
    return used_ > 0 && rms < options_.max_rms;
  }

 private:
  // One controller period: advance the motor to this estimate's sample instant, then update
  // the torque from the new tracking error.
  void step(const edgestamp::msg::Estimate& e) {
    ++received_;
    const double latency_us = static_cast<double>(steady_ns() - e.source_publish_time_ns()) / 1e3;
    latency_sum_us_ += latency_us;
    latency_max_us_ = std::max(latency_max_us_, latency_us);
    if ((e.status() & 0xFFFF0000u) != 0) note_host_bits(e);
    const bool valid = (e.status() & EDGESTAMP_STATUS_VALID) != 0;

    if (!started_) {
      if (!valid) { ++not_valid_; return; }
      // Take over a motor that already moves with the load, so the RMS shows the steady
      // tracking, not the start-up transient.
      motor_.position = e.position();
      motor_.velocity = e.velocity();
      started_ = true;
    } else {
      if (e.source_sequence_number() <= last_sequence_) return;  // a duplicate: nothing new
      // The motor runs on the card's sample clock, not on arrival times: DDS latency delays
      // the update, it does not stretch the physics. A gap means periods with the old torque.
      const auto periods = e.source_sequence_number() - last_sequence_;
      gaps_ += periods - 1;
      const double dt = (e.sample_time_s() - last_time_s_) / static_cast<double>(periods);
      for (unsigned long long k = 0; k < periods; ++k) motor_.step(torque_, dt);
    }
    last_sequence_ = e.source_sequence_number();
    last_time_s_ = e.sample_time_s();
    // An estimate without VALID is not to be used: keep the torque, update nothing.
    if (!valid) { ++not_valid_; return; }

    const controller::Reference ref{e.position(), e.velocity(), e.acceleration()};
    const double error = ref.position - motor_.position;
    torque_ = controller::torque_for(motor_, gains_, ref);
    ++used_;
    sum_sq_error_ += error * error;
    sum_sq_torque_ += torque_ * torque_;
    peak_torque_ = std::max(peak_torque_, std::abs(torque_));
  }

  // Host bits say what happened upstream of the estimator: lost batches (SEQUENCE_GAP), an
  // estimator restart (AXIS_RESET), a refused batch with values held (INVALID_BATCH).
  void note_host_bits(const edgestamp::msg::Estimate& e) {
    namespace st = edgestamp::status;
    if (++host_flagged_ > 10) return;  // the count is in the report; the first few are logged
    const std::uint32_t s = e.status();
    std::fprintf(stderr, "controller: sample %llu status 0x%08x%s%s%s%s\n",
                 static_cast<unsigned long long>(e.source_sequence_number()), s,
                 (s & st::kSequenceGap) ? " SEQUENCE_GAP" : "", (s & st::kAxisReset) ? " AXIS_RESET" : "",
                 (s & st::kInvalidBatch) ? " INVALID_BATCH" : "", (s & st::kStale) ? " STALE" : "");
  }

  const Options options_;
  controller::Motor motor_;
  const controller::Gains gains_;
  std::mutex mutex_;
  fdds::InstanceHandle_t instance_;  // of (axis, estimator), once its first sample arrived
  bool started_ = false;
  unsigned long long last_sequence_ = 0, received_ = 0, not_valid_ = 0, host_flagged_ = 0, gaps_ = 0,
                     used_ = 0, late_ = 0, pending_misses_ = 0;
  int liveliness_lost_ = 0;
  double last_time_s_ = 0.0, torque_ = 0.0, sum_sq_error_ = 0.0, sum_sq_torque_ = 0.0,
         peak_torque_ = 0.0, latency_sum_us_ = 0.0, latency_max_us_ = 0.0;
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--domain") o.domain = std::stoi(value);
    else if (flag == "--axis") o.axis = static_cast<unsigned>(std::stoul(value));
    else if (flag == "--estimator") o.estimator = value;
    else if (flag == "--seconds") o.seconds = std::stod(value);
    else if (flag == "--prefix") o.prefix = value;
    else if (flag == "--rate-hz") o.rate_hz = std::stod(value);
    else if (flag == "--max-rms") o.max_rms = std::stod(value);
    else return false;
  }
  return argc % 2 == 1 && o.estimator.size() < 32 && o.rate_hz > 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  try {
    if (!parse(argc, argv, options)) throw std::invalid_argument("bad arguments");
  } catch (const std::exception&) {
    std::fprintf(stderr, "usage: controller [--domain N] [--axis N] [--estimator NAME] [--seconds S]"
                         " [--prefix P] [--rate-hz HZ] [--max-rms RAD]\n");
    return 2;
  }
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  Controller controller(options);  // declared first: it outlives every entity that calls it
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  pqos.name("controller_example");
  // Shared memory only, as the edgestamp nodes use it: same host, no UDP sockets, no multicast.
  pqos.transport().use_builtin_transports = false;
  pqos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  fdds::DomainParticipant* participant = factory->create_participant(options.domain, pqos);
  if (participant == nullptr) { std::fprintf(stderr, "controller: no participant\n"); return 1; }

  fdds::TypeSupport type(new edgestamp::msg::EstimatePubSubType());
  type.register_type(participant);
  fdds::Topic* topic = participant->create_topic(options.prefix + "estimates", type.get_type_name(),
                                                fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  // The runtime's QoS. Reliable keep-last 16: a lost sample is resent while it is still
  // recent, and a slow reader never blocks the host. Volatile: no old estimates at start.
  fdds::DataReaderQos rqos = subscriber->get_default_datareader_qos();
  rqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rqos.history().depth = 16;
  rqos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // Every axis x estimator is an instance; Fast DDS's default of 10 would refuse the 11th.
  rqos.resource_limits().max_instances = 256;
  rqos.resource_limits().max_samples_per_instance = 16;
  rqos.resource_limits().max_samples = 256 * 16;
  // Two periods without an estimate is a late one. Must be >= the host's offered deadline.
  const double deadline_s = 2.0 / options.rate_hz;
  rqos.deadline().period = eprosima::fastrtps::Duration_t(deadline_s);
  // Automatic liveliness, 0.5 s lease: a host gone silent that long is gone.
  rqos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  rqos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0.5);
  fdds::DataReader* reader =
      topic && subscriber ? subscriber->create_datareader(topic, rqos, &controller) : nullptr;

  if (reader != nullptr) {
    std::fprintf(stderr, "controller: domain %d, topic %sestimates, axis %u, estimator %s\n",
                 options.domain, options.prefix.c_str(), options.axis, options.estimator.c_str());
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.seconds);
    while (!g_stop.load() && (options.seconds <= 0.0 || std::chrono::steady_clock::now() < until))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } else {
    std::fprintf(stderr, "controller: Fast DDS refused the topic, subscriber or reader\n");
  }

  // Delete everything, so the shared-memory segments in /dev/shm go with the process.
  if (reader != nullptr) reader->set_listener(nullptr);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  const bool ok = reader != nullptr && controller.report();
  return ok ? 0 : 1;
}
