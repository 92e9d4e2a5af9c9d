#include "edgestamp/config/dds_settings.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

std::vector<std::string> text_list(const ConfigNode& parent, const std::string& key,
                                   std::vector<std::string> fallback) {
  const auto node = parent.optional_child(key);
  if (!node) return fallback;
  std::vector<std::string> out;
  for (const ConfigNode& element : node->elements()) out.push_back(element.scalar());
  return out;
}

TopicQos read_qos(const ConfigNode& dds, const std::string& key, TopicQos qos) {
  const auto node = dds.optional_child(key);
  if (!node) return qos;
  qos.reliable = node->choice("reliability", qos.reliable ? "reliable" : "best_effort",
                              {"reliable", "best_effort"}) == "reliable";
  qos.depth = static_cast<int>(node->integer("depth", qos.depth, 1, 10'000));
  qos.deadline_periods = node->number("deadline_periods", qos.deadline_periods);
  if (!(qos.deadline_periods >= 0.0) || !std::isfinite(qos.deadline_periods)) {
    node->fail_at("deadline_periods", "must be a number >= 0 (0: none)");
  }
  qos.lease_s = node->number("lease_s", qos.lease_s);
  if (qos.lease_s < 0.0) node->fail_at("lease_s", "must be >= 0 (0: infinite)");
  node->reject_unknown();
  return qos;
}

// The UDPv4 transport takes dotted IPv4 addresses only; anything else (a host name, an
// interface name, a typo) would be accepted by Fast DDS and match nothing.
bool is_ipv4(const std::string& text) {
  in_addr address{};
  return ::inet_pton(AF_INET, text.c_str(), &address) == 1;
}

// The IPv4 addresses of this machine's interfaces, as text.
std::vector<std::string> local_ipv4_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  const std::unique_ptr<ifaddrs, decltype(&::freeifaddrs)> owner(list, &::freeifaddrs);
  for (const ifaddrs* entry = list; entry != nullptr; entry = entry->ifa_next) {
    if (entry->ifa_addr == nullptr || entry->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* address = reinterpret_cast<const sockaddr_in*>(entry->ifa_addr);
    if (::inet_ntop(AF_INET, &address->sin_addr, text, sizeof text) != nullptr) {
      out.emplace_back(text);
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

// A whitelisted interface that is not on this machine leaves the participant without a
// usable locator: it starts, matches nothing and delivers nothing. Refused here instead.
void check_udp_addresses(const ConfigNode& dds, const DdsSettings& s) {
  const std::vector<std::string> local = local_ipv4_addresses();
  for (const std::string& address : s.interfaces) {
    if (!is_ipv4(address)) {
      dds.fail_at("interfaces", "'" + address + "' is not an IPv4 address (a.b.c.d)");
    }
    if (!local.empty() && std::find(local.begin(), local.end(), address) == local.end()) {
      dds.fail_at("interfaces",
                  "'" + address +
                      "' is not an address of this machine (its addresses: " + joined(local) + ")");
    }
  }
  for (const std::string& address : s.peers) {
    if (!is_ipv4(address)) {
      dds.fail_at("peers", "'" + address + "' is not an IPv4 address (a.b.c.d)");
    }
  }
}

// DDS topic names are at most 255 characters (Fast DDS's string_255); the prefix is followed
// by the longest topic suffix, "estimate_frames".
constexpr std::size_t kMaxTopicPrefix = 255 - 15;

void check_topic_prefix(const ConfigNode& dds, const std::string& prefix) {
  if (prefix.size() > kMaxTopicPrefix) {
    dds.fail_at("topic_prefix", std::to_string(prefix.size()) + " characters: at most " +
                                    std::to_string(kMaxTopicPrefix) +
                                    " (DDS topic names are at most 255)");
  }
  for (const char c : prefix) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte <= ' ' || byte >= 0x7f) {
      dds.fail_at("topic_prefix",
                  "must be printable ASCII without spaces (letters, digits, "
                  "'_', '/', ...)");
    }
  }
}

// ROS 2 topic names (rmw_validate_full_topic_name, design.ros2.org "Topic and Service
// names"): the ROS name of a topic is "/" + prefix + suffix, and it may hold letters, digits,
// '_' and '/' only, no "//", no token starting with a digit, at most 247 characters (255 less
// 8 that rmw reserves for its prefixes). Fast DDS would take any of these; a ROS 2 node could
// then not name the topic, and `ros2 topic echo` would refuse it.
constexpr std::size_t kMaxRos2TopicName = 255 - 8;
constexpr std::size_t kMaxRos2TopicPrefix = kMaxRos2TopicName - 1 - 15;  // "/", "estimate_frames"

bool is_ros2_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '/';
}

void check_ros2_topic_prefix(const ConfigNode& dds, const std::string& prefix) {
  const auto fail = [&](const std::string& what) {
    dds.fail_at("topic_prefix", "'" + prefix + "': " + what + " (naming: ros2)");
  };
  if (prefix.size() > kMaxRos2TopicPrefix) {
    fail(std::to_string(prefix.size()) + " characters: at most " +
         std::to_string(kMaxRos2TopicPrefix) + " (ROS 2 topic names are at most 247)");
  }
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    const char c = prefix[i];
    if (!is_ros2_name_char(c)) {
      fail("ROS 2 topic names allow letters, digits, '_' and '/' only, not '" + std::string(1, c) +
           "'");
    }
    const bool token_start = i == 0 || prefix[i - 1] == '/';
    if (token_start && c == '/') {
      fail(i == 0 ? "starts with '/': the prefix follows ROS 2's root '/' (rt/ on the wire)"
                  : "'//': ROS 2 topic names have no empty token");
    }
    if (token_start && c >= '0' && c <= '9') fail("a ROS 2 topic name token starts with a digit");
  }
}

template <typename Transports>
std::vector<std::string> names_of(const Transports& transports) {
  std::vector<std::string> names;
  for (Transport t : transports) names.emplace_back(transport_name(t));
  return names;
}

}  // namespace

const char* transport_name(Transport transport) {
  switch (transport) {
    case Transport::kSharedMemory:
      return "shm";
    case Transport::kUdp:
      return "udp";
    case Transport::kIntraprocess:
      return "intraprocess";
    case Transport::kXml:
      return "xml";
  }
  return "?";
}

Transport parse_transport(std::string_view name) {
  std::string valid;
  for (Transport t : kTransports) {
    if (name == transport_name(t)) return t;
    valid += (valid.empty() ? "" : ", ") + std::string(transport_name(t));
  }
  throw Error("unknown transport '" + std::string(name) + "' (valid: " + valid + ")");
}

std::vector<std::string> transport_names() { return names_of(kTransports); }

std::vector<std::string> transport_names(std::initializer_list<Transport> transports) {
  return names_of(transports);
}

const char* profile_name(DdsProfile profile) {
  return profile == DdsProfile::kLowLatency ? "low_latency" : "default";
}

DdsSettings with_profile(DdsSettings s, DdsProfile profile) {
  s.profile = profile;
  if (profile != DdsProfile::kLowLatency) return s;
  // A sample repaired after a lost packet arrives a period or more late, when the controller
  // has used the next one: best-effort drops it instead, and the host counts the gap.
  s.events.reliable = false;
  s.estimates.reliable = false;
  // Loans need plain types: per_period frames hold sequences (docs/runtime.md).
  s.zero_copy = !s.per_period();
  return s;
}

DdsSettings read_dds_settings(const std::optional<ConfigNode>& dds) {
  DdsSettings s;
  if (!dds) return s;
  // The profile and the layout first: the profile's defaults depend on the layout, and every
  // other key overrides them.
  s.samples = dds->choice("samples", "per_axis", {"per_axis", "per_period"}) == "per_period"
                  ? SampleLayout::kPerPeriod
                  : SampleLayout::kPerAxis;
  s = with_profile(s, dds->choice("profile", "default", {"default", "low_latency"}) == "low_latency"
                          ? DdsProfile::kLowLatency
                          : DdsProfile::kDefault);
  // Fast DDS's own tests keep ids <= 232 so that every port they derive stays valid.
  s.domain_id = static_cast<int>(dds->integer("domain_id", 0, 0, 232));
  s.transport = parse_transport(dds->choice("transport", "shm", transport_names()));
  s.interfaces = text_list(*dds, "interfaces", s.interfaces);
  s.peers = text_list(*dds, "peers", s.peers);
  s.topic_prefix = dds->text("topic_prefix", s.topic_prefix);
  check_topic_prefix(*dds, s.topic_prefix);
  s.naming = dds->choice("naming", "native", {"native", "ros2"}) == "ros2" ? Naming::kRos2
                                                                           : Naming::kNative;
  if (s.ros2()) check_ros2_topic_prefix(*dds, s.topic_prefix);
  if (s.transport == Transport::kUdp) check_udp_addresses(*dds, s);
  s.profiles_file = dds->path_value("profiles_file", "");  // relative to the config file
  if (s.transport == Transport::kXml && s.profiles_file.empty()) {
    dds->fail_at("transport", "'xml' needs dds.profiles_file");
  }
  s.events = read_qos(*dds, "events", s.events);
  s.estimates = read_qos(*dds, "estimates", s.estimates);
  s.zero_copy = dds->boolean("zero_copy", s.zero_copy);
  s.reader = dds->choice("reader", s.reader == ReaderWakeup::kWaitSet ? "waitset" : "listener",
                         {"listener", "waitset"}) == "waitset"
                 ? ReaderWakeup::kWaitSet
                 : ReaderWakeup::kListener;
  s.stale_after_periods = dds->number("stale_after_periods", s.stale_after_periods);
  if (!(s.stale_after_periods >= 0.0) || !std::isfinite(s.stale_after_periods)) {
    dds->fail_at("stale_after_periods", "must be a number >= 0 (0: never)");
  }
  if (s.zero_copy && s.per_period()) {
    dds->fail_at("zero_copy", "needs samples: per_axis (frames hold sequences: not plain types)");
  }
  dds->reject_unknown();
  return s;
}

}  // namespace edgestamp
