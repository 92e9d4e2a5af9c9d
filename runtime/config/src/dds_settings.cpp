#include "edgestamp/config/dds_settings.hpp"

#include <cmath>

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

TopicQos read_qos(const ConfigNode& dds, const std::string& key) {
  TopicQos qos;
  const auto node = dds.optional_child(key);
  if (!node) return qos;
  qos.reliable = node->choice("reliability", "reliable", {"reliable", "best_effort"}) == "reliable";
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

DdsSettings read_dds_settings(const std::optional<ConfigNode>& dds) {
  DdsSettings s;
  if (!dds) return s;
  // Fast DDS's own tests keep ids <= 232 so that every port they derive stays valid.
  s.domain_id = static_cast<int>(dds->integer("domain_id", 0, 0, 232));
  s.transport = parse_transport(dds->choice("transport", "shm", transport_names()));
  s.interfaces = text_list(*dds, "interfaces", s.interfaces);
  s.peers = text_list(*dds, "peers", s.peers);
  s.topic_prefix = dds->text("topic_prefix", s.topic_prefix);
  s.profiles_file = dds->text("profiles_file", "");
  if (s.transport == Transport::kXml && s.profiles_file.empty()) {
    dds->fail_at("transport", "'xml' needs dds.profiles_file");
  }
  s.events = read_qos(*dds, "events");
  s.estimates = read_qos(*dds, "estimates");
  s.zero_copy = dds->boolean("zero_copy", s.zero_copy);
  s.stale_after_periods = dds->number("stale_after_periods", s.stale_after_periods);
  if (!(s.stale_after_periods >= 0.0) || !std::isfinite(s.stale_after_periods)) {
    dds->fail_at("stale_after_periods", "must be a number >= 0 (0: never)");
  }
  s.samples = dds->choice("samples", "per_axis", {"per_axis", "per_period"}) == "per_period"
                  ? SampleLayout::kPerPeriod
                  : SampleLayout::kPerAxis;
  if (s.zero_copy && s.per_period()) {
    dds->fail_at("zero_copy", "needs samples: per_axis (frames hold sequences: not plain types)");
  }
  dds->reject_unknown();
  return s;
}

}  // namespace edgestamp
