// The DDS tests' common set-up: a subscriber, a host and a card in one process, each its own
// participant, as separate nodes would be.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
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

// What a subscriber took, by axis and estimator name, in arrival order, without the host's
// STALE republications: a deadline missed on a loaded machine, or a card that has ended,
// republishes the last estimates flagged STALE, which are not new samples
// (tests/dds/test_stale.cpp checks those).
class FreshEstimates {
 public:
  using ByEstimator = std::map<std::string, std::vector<msg::Estimate>>;

  // The subscriber's callback. With intraprocess delivery the host calls it while holding its
  // own lock: never hold this collector's lock while calling into the host.
  std::function<void(const msg::Estimate&)> callback() {
    return [this](const msg::Estimate& e) {
      if ((e.status() & status::kStale) != 0) return;
      const std::lock_guard<std::mutex> lock(mutex_);
      by_axis_[e.axis()][e.estimator().data()].push_back(e);
    };
  }

  ByEstimator of_axis(std::uint32_t axis) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto found = by_axis_.find(axis);
    return found == by_axis_.end() ? ByEstimator{} : found->second;
  }

  std::size_t axes() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return by_axis_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::uint32_t, ByEstimator> by_axis_;
};

// Runs the card paced at its rate to its end, then waits up to 20 s until the subscriber has
// `estimates_per_batch` estimates for every batch the card wrote.
inline CardNodeStats run_card_and_wait(InProcessNodes& nodes, std::size_t estimates_per_batch) {
  const std::atomic<bool> never{false};
  const CardNodeStats stats = nodes.card.run(never, 0, true);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (nodes.subscriber.received() < estimates_per_batch * stats.batches &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return stats;
}

// What the host published (by estimator name, in arrival order) is exactly what compare
// computes for the same card: every sample, in order, none twice, bit for bit.
inline void expect_same_as_compare(
    const std::map<std::string, std::vector<msg::Estimate>>& received,
    const ScenarioRun& reference) {
  for (const EstimatorRun& run : reference.estimators) {
    const auto found = received.find(run.name);
    ASSERT_NE(found, received.end()) << run.name << ": nothing received";
    const auto& got = found->second;
    const auto& expected = run.estimates;
    ASSERT_EQ(got.size(), expected.size())
        << run.name << ": first sequence "
        << (got.empty() ? 0 : got.front().source_sequence_number()) << ", last "
        << (got.empty() ? 0 : got.back().source_sequence_number());
    for (std::size_t k = 0; k < got.size(); ++k) {
      ASSERT_EQ(got[k].source_sequence_number(), k) << run.name;  // in order, none lost
      ASSERT_EQ(got[k].velocity(), expected[k].velocity) << run.name << " " << k;
      ASSERT_EQ(got[k].acceleration(), expected[k].acceleration) << run.name << " " << k;
      ASSERT_EQ(got[k].position(), expected[k].position) << run.name << " " << k;
      // LATE is what timing alone may add (a loaded machine delaying a batch past the stale
      // threshold): then VALID is cleared and the numbers are the same.
      const bool late = (got[k].status() & status::kLate) != 0;
      ASSERT_EQ(got[k].status(),
                late ? (expected[k].status | status::kLate) & ~status::kValid : expected[k].status)
          << run.name << " " << k;
    }
  }
}

}  // namespace edgestamp::test
