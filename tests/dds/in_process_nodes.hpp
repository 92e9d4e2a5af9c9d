// The DDS tests' common set-up: a subscriber, a host and a card in one process, each its own
// participant, as separate nodes would be.
#pragma once

#include <functional>
#include <memory>
#include <utility>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/dds/estimator_host.hpp"

namespace edgestamp::test {

struct InProcessNodes {
  // `on_estimate` sees every estimate the subscriber takes, STALE ones included.
  InProcessNodes(const RuntimeConfig& config, std::shared_ptr<const PluginLibrary> plugin,
                 std::function<void(const msg::Estimate&)> on_estimate)
      : subscriber_dds(config.dds, "test_subscriber", config.rate_hz),
        subscriber(subscriber_dds, false, std::move(on_estimate)),
        host_dds(config.dds, "test_host", config.rate_hz),
        host(config, std::move(plugin), host_dds),
        card_dds(config.dds, "test_card", config.rate_hz),
        card(config, card_dds) {}

  // Both sides of both links: a reader that has not matched the writer yet misses what the
  // writer sends meanwhile.
  bool matched(double timeout_s = 10.0) const {
    return card.wait_for_readers(1, timeout_s) && host.wait_for_writers(1, timeout_s) &&
           host.wait_for_estimate_readers(1, timeout_s) &&
           subscriber.wait_for_writers(1, timeout_s);
  }

  // Contexts before the entities that use them: destroyed after them.
  DdsContext subscriber_dds;
  EstimateMonitor subscriber;
  DdsContext host_dds;
  EstimatorHost host;
  DdsContext card_dds;
  CardNode card;
};

}  // namespace edgestamp::test
