// The `dds` section of a runtime configuration: domain, transport and QoS of the topics.
#pragma once

#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "edgestamp/config/config_node.hpp"

namespace edgestamp {

enum class Transport { kSharedMemory, kUdp, kIntraprocess, kXml };
inline constexpr std::array<Transport, 4> kTransports{Transport::kSharedMemory, Transport::kUdp,
                                                      Transport::kIntraprocess, Transport::kXml};

// What one DDS sample carries. Fast DDS's cost is per sample (a write, a heartbeat, a take, a
// wake-up: 5-20 us each), so a host with many axes wants few samples per period.
enum class SampleLayout {
  kPerAxis,    // one event batch per axis, one estimate per axis and estimator (keyed by them)
  kPerPeriod,  // one event frame per card node, one estimate frame per event frame
};

// Topic and type names on the wire (dds.naming). Every node of a domain must use the same.
enum class Naming {
  kNative,  // <prefix>events, type edgestamp::msg::EncoderEventBatch, keyed by axis
  // rt/<prefix>events, type edgestamp_msgs::msg::dds_::EncoderEventBatch_, keyless: what a
  // ROS 2 node (rmw_fastrtps, rmw_cyclonedds) subscribing to /<prefix>events expects, with
  // the same CDR (docs/ros2.md).
  kRos2,
};

// How a node's reader learns that samples arrived (dds.reader).
enum class ReaderWakeup {
  kListener,  // Fast DDS calls on_data_available on its own thread
  kWaitSet,   // a thread of ours waits on the reader's status condition, then takes
};

// dds.profile: a set of defaults for the keys below (a key the config sets wins).
enum class DdsProfile {
  kDefault,     // reliable, keep last 16, listener: nothing lost that a repair can save
  kLowLatency,  // best-effort, data-sharing with loans, a waitset thread (docs/runtime.md)
};

struct TopicQos {
  bool reliable = true;  // retransmit a lost sample while it is still in the history
  int depth = 16;        // keep-last history: bounded memory, a writer never blocks
  // DDS deadline QoS (0: none). Off by default: Fast DDS 2.9 re-arms a timer per sample,
  // which cost ~40 % of a core at 4 kHz; the host's own watchdog (stale_after_periods) flags
  // silent cards instead. A controller that wants Fast DDS to tell it of a silent host sets
  // it on `estimates` (writer and reader must agree: offered <= requested).
  double deadline_periods = 0;
  double lease_s = 0.5;  // liveliness: a node silent this long is gone
};

struct DdsSettings {
  int domain_id = 0;
  Transport transport = Transport::kSharedMemory;
  std::vector<std::string> interfaces{"127.0.0.1"};  // UDP: interface whitelist
  std::vector<std::string> peers{"127.0.0.1"};       // UDP: unicast initial peers (no multicast)
  std::string topic_prefix = "edgestamp/";
  std::string profiles_file;  // Fast DDS XML; with transport `xml` it defines the transports
  TopicQos events;
  TopicQos estimates;
  // Fast DDS data-sharing with loaned samples: on one host, samples are built in place in the
  // writer's shared-memory pool and read from there, without a copy or CDR serialization.
  // Fast DDS 2.9 shares only keyless types, so the topics are then registered without their
  // key: every node of a domain must agree on it (a keyless endpoint never matches a keyed
  // one), and depth and deadline count for the whole topic rather than per axis.
  bool zero_copy = false;
  DdsProfile profile = DdsProfile::kDefault;
  ReaderWakeup reader = ReaderWakeup::kListener;
  SampleLayout samples = SampleLayout::kPerAxis;
  Naming naming = Naming::kNative;
  // The host republishes an axis's last estimates flagged STALE when its card has been
  // silent this many controller periods (0: never).
  double stale_after_periods = 2;
  bool per_period() const { return samples == SampleLayout::kPerPeriod; }
  bool ros2() const { return naming == Naming::kRos2; }
  // Types registered without their @key: data-sharing needs it, and ROS 2 types have none.
  bool keyless() const { return zero_copy || ros2(); }
};

// Reads the `dds` map (absent: the defaults). Unknown keys are errors.
DdsSettings read_dds_settings(const std::optional<ConfigNode>& dds);

// The settings `profile` gives a layout before the config's own keys: for kLowLatency
// best-effort events and estimates, zero_copy where the layout allows loans (per_axis) and
// the waitset reader. Everything else as `base`.
DdsSettings with_profile(DdsSettings base, DdsProfile profile);
const char* profile_name(DdsProfile profile);

// A transport's name, as dds.transport and every --transport spell it.
const char* transport_name(Transport transport);

// The transport of that name. Throws edgestamp::Error naming the valid ones for any other.
Transport parse_transport(std::string_view name);

// The names of every transport (kTransports): what dds.transport accepts.
std::vector<std::string> transport_names();
// The names of a command's subset, in that order: its --transport check (CLI::IsMember).
std::vector<std::string> transport_names(std::initializer_list<Transport> transports);

}  // namespace edgestamp
