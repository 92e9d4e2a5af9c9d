// A card read through a driver library (card_abi.h) on the DDS path: its estimates arrive at a
// subscriber exactly as compare computes them from the same driver, and a driver that stops
// delivering samples gets its axes flagged STALE while the card node stays stoppable.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "in_process_nodes.hpp"

namespace edgestamp {
namespace {

std::string fixture_card(const std::string& parameters, const std::string& more = "") {
  return std::string("  type: driver\n  driver: ") + EDGESTAMP_TEST_CARD_DRIVER +
         "\n  parameters: {" + parameters + "}\n" + more;
}

TEST(DriverCards, AnOutOfTreeDriversEstimatesArriveAtASubscriberAsCompareComputesThem) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.card = fixture_card("axes: 2, samples: 300, counts_per_sample: 1.25");
  c.axes = "2";
  c.estimators = {"naive", "ts0"};
  c.depth = 1000;
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "drv.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  test::FreshEstimates received;
  {
    test::InProcessNodes nodes(config, plugin, received.callback());
    ASSERT_TRUE(nodes.matched());
    EXPECT_EQ(test::run_card_and_wait(nodes, 2).batches, 600u);
  }
  // compare reads axis 0 of the same driver (a card of its own: one axis per scenario).
  const std::string scenario =
      std::string("card: {type: driver, driver: ") + EDGESTAMP_TEST_CARD_DRIVER +
      ", parameters: {axes: 2, samples: 300, counts_per_sample: 1.25}}\n"
      "estimators:\n  - {name: naive, type: naive_difference}\n"
      "  - {name: ts0, type: time_stamping, events: 5, order: 2, skip: 0}\n";
  const CompareConfig compare = load_compare_config(ConfigNode::from_string(scenario, "c.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  ASSERT_EQ(received.axes(), 2u);
  test::expect_same_as_compare(received.of_axis(0), reference);
  test::expect_same_as_compare(received.of_axis(1), reference);  // both axes turn alike
  // 1.25 counts per 1 ms period of a 400-count revolution: 19.63 rad/s, which time stamping
  // recovers from the edges' time stamps once warmed up.
  const msg::Estimate last = received.of_axis(0)["ts0"].back();
  EXPECT_NEAR(last.velocity(), 1.25 * 1000 * 2 * 3.141592653589793 / 400, 1e-3);
}

TEST(DriverCards, ADriverThatStopsSamplingGetsItsAxisFlaggedStaleAndTheNodeStaysStoppable) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.card =
      fixture_card("mode: stall, bad_sample: 50", "  paced_by: driver\n  stall_timeout_s: 0.02\n");
  c.estimators = {"naive"};
  c.stale_after_periods = 5;
  c.depth = 1000;
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "drv.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  std::mutex mutex;
  std::vector<msg::Estimate> received;
  test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    received.push_back(e);
  });
  ASSERT_TRUE(nodes.matched());
  std::atomic<bool> stop{false};
  CardNodeStats stats;
  std::thread card([&] { stats = nodes.card.run(stop, 0, true); });
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto asked = std::chrono::steady_clock::now();
  stop = true;
  card.join();
  // Stoppable between stalled reads: within a few stall timeouts of the request.
  EXPECT_LT(std::chrono::steady_clock::now() - asked, std::chrono::seconds(3));
  EXPECT_EQ(stats.periods, 50u);
  EXPECT_GE(stats.stalls, 5u);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GE(received.size(), 51u);
  std::size_t fresh = 0;
  for (const msg::Estimate& e : received) {
    if ((e.status() & status::kStale) == 0) ++fresh;
  }
  EXPECT_EQ(fresh, 50u);
  const msg::Estimate& stale = received.back();
  EXPECT_NE(stale.status() & status::kStale, 0u) << status::describe(stale.status());
  EXPECT_EQ(stale.status() & status::kValid, 0u);
  EXPECT_EQ(stale.source_sequence_number(), 49u);
}

}  // namespace
}  // namespace edgestamp
