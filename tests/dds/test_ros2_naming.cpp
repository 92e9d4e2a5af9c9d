// dds.naming: ros2 (issue 16): the topics and types ROS 2's rmw layers use (rt/<prefix>...,
// edgestamp_msgs::msg::dds_::X_, keyless), and the nodes work as in the native mode: card,
// host and subscriber (echo's and monitor's EstimateMonitor) in ros2 mode give exactly what
// compare computes, per axis and per period. Another vendor's reader: tests/ros2.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "in_process_nodes.hpp"

namespace edgestamp {
namespace {

struct WireName {
  TopicKind topic;
  const char* topic_name;
  const char* type_name;
  bool keyed;
};

// What a DdsContext registers, seen on a writer of each topic.
void expect_names(const std::string& naming, const std::vector<WireName>& expected) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  const std::string yaml = test::dds_test_yaml(c) + "  naming: " + naming + "\n";
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  DdsContext dds(config.dds, "test_names", config.rate_hz);
  for (const WireName& w : expected) {
    const auto* writer = dds.create_writer(w.topic);
    ASSERT_NE(writer, nullptr);
    EXPECT_EQ(writer->get_topic()->get_name(), w.topic_name) << naming;
    EXPECT_EQ(writer->get_topic()->get_type_name(), w.type_name) << naming;
    EXPECT_EQ(writer->get_type()->m_isGetKeyDefined, w.keyed) << naming << " " << w.topic_name;
  }
}

TEST(Ros2Naming, Ros2RegistersRos2TopicsAndKeylessRos2TypesAndNativeIsUnchanged) {
  expect_names("native",
               {{TopicKind::kEvents, "edgestamp/events", "edgestamp::msg::EncoderEventBatch", true},
                {TopicKind::kEstimates, "edgestamp/estimates", "edgestamp::msg::Estimate", true},
                {TopicKind::kTruth, "edgestamp/truth", "edgestamp::msg::GroundTruth", true},
                {TopicKind::kEventFrames, "edgestamp/event_frames",
                 "edgestamp::msg::EncoderEventFrame", true},
                {TopicKind::kEstimateFrames, "edgestamp/estimate_frames",
                 "edgestamp::msg::EstimateFrame", true},
                {TopicKind::kTruthFrames, "edgestamp/truth_frames",
                 "edgestamp::msg::GroundTruthFrame", true}});
  expect_names("ros2", {{TopicKind::kEvents, "rt/edgestamp/events",
                         "edgestamp_msgs::msg::dds_::EncoderEventBatch_", false},
                        {TopicKind::kEstimates, "rt/edgestamp/estimates",
                         "edgestamp_msgs::msg::dds_::Estimate_", false},
                        {TopicKind::kTruth, "rt/edgestamp/truth",
                         "edgestamp_msgs::msg::dds_::GroundTruth_", false},
                        {TopicKind::kEventFrames, "rt/edgestamp/event_frames",
                         "edgestamp_msgs::msg::dds_::EncoderEventFrame_", false},
                        {TopicKind::kEstimateFrames, "rt/edgestamp/estimate_frames",
                         "edgestamp_msgs::msg::dds_::EstimateFrame_", false},
                        {TopicKind::kTruthFrames, "rt/edgestamp/truth_frames",
                         "edgestamp_msgs::msg::dds_::GroundTruthFrame_", false}});
}

class Ros2Nodes : public ::testing::TestWithParam<std::string> {};

TEST_P(Ros2Nodes, CardHostAndSubscriberInRos2ModeGiveWhatCompareComputes) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.duration_s = 1.0;
  // Keyless: the history is per topic, not per axis and estimator (docs/ros2.md), so deep
  // enough for every estimate of the run: 2 axes x 3 estimators x 1000 periods. (2500 lost
  // the oldest unread estimates when an ASan-slowed subscriber fell 0.4 s behind.)
  c.depth = 2 * 3 * 1000;
  c.samples = GetParam();
  c.axes = "[{id: 0}, {id: 4}]";
  const std::string yaml = test::dds_test_yaml(c) + "  naming: ros2\n";
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  ASSERT_TRUE(config.dds.ros2());
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  test::FreshEstimates received;
  {
    test::InProcessNodes nodes(config, plugin, received.callback());
    ASSERT_TRUE(nodes.matched());
    EXPECT_EQ(test::run_card_and_wait(nodes, 3).batches, 2u * 1000u);  // 2 axes
  }
  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  for (std::uint32_t axis : {0u, 4u}) {  // identical cards: the same estimates
    SCOPED_TRACE("axis " + std::to_string(axis));
    test::expect_same_as_compare(received.of_axis(axis), reference);
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, Ros2Nodes, ::testing::Values("per_axis", "per_period"));

// Keyless topics have one instance for every axis: the host's watchdog must still see one
// card of two fall silent while the other runs (before: the other card's samples kept the
// only instance fresh, and the silent card's axes were never flagged STALE while it ran).
class Ros2Stale : public ::testing::TestWithParam<std::string> {};

TEST_P(Ros2Stale, OneSilentCardOfTwoIsFlaggedStaleWhileTheOtherRuns) {
  using Clock = std::chrono::steady_clock;
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.duration_s = 60;
  c.seed.reset();
  c.estimators = {"naive"};
  c.samples = GetParam();
  c.stale_after_periods = 5;
  c.depth = 1000;
  const auto config_of = [&](const char* axes) {
    c.axes = axes;
    const std::string yaml = test::dds_test_yaml(c) + "  naming: ros2\n";
    return load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  };
  const RuntimeConfig host_config = config_of("[{id: 0}, {id: 7}]");
  const RuntimeConfig first_config = config_of("[{id: 0}]");
  const RuntimeConfig second_config = config_of("[{id: 7}]");
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  // Per axis: when a STALE estimate for its last batch (sequence 199 for the first card)
  // arrived; a loaded machine may flag earlier batches mid-run too, which says nothing here.
  std::map<std::uint32_t, std::map<std::uint64_t, Clock::time_point>> stale_at;
  DdsContext subscriber_dds(host_config.dds, "test_subscriber", host_config.rate_hz);
  EstimateMonitor subscriber(subscriber_dds, false, [&](const msg::Estimate& e) {
    if ((e.status() & status::kStale) == 0) return;
    std::lock_guard<std::mutex> lock(mutex);
    stale_at[e.axis()].emplace(e.source_sequence_number(), Clock::now());
  });
  DdsContext host_dds(host_config.dds, "test_host", host_config.rate_hz);
  EstimatorHost host(host_config, plugin, host_dds);
  DdsContext first_dds(first_config.dds, "test_card_1", first_config.rate_hz);
  CardNode first(first_config, first_dds);
  DdsContext second_dds(second_config.dds, "test_card_2", second_config.rate_hz);
  CardNode second(second_config, second_dds);
  ASSERT_TRUE(first.wait_for_readers(1, 10.0));
  ASSERT_TRUE(second.wait_for_readers(1, 10.0));
  ASSERT_TRUE(host.wait_for_writers(2, 10.0));
  ASSERT_TRUE(host.wait_for_estimate_readers(1, 10.0));
  ASSERT_TRUE(subscriber.wait_for_writers(1, 10.0));

  const std::atomic<bool> never{false};
  std::thread side([&] { first.run(never, 200, true); });  // then silent, as if it had died
  second.run(never, 800, true);                            // 600 ms longer
  const Clock::time_point second_done = Clock::now();
  side.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));

  std::lock_guard<std::mutex> lock(mutex);
  const auto last = stale_at[0].find(199);
  ASSERT_NE(last, stale_at[0].end()) << "the silent card's axis was never flagged STALE";
  EXPECT_LT(last->second, second_done) << "axis 0 was flagged only once the other card stopped";
  EXPECT_EQ(stale_at[7].count(799), 1u);  // and the second card's axis once it stopped
}

INSTANTIATE_TEST_SUITE_P(Layouts, Ros2Stale, ::testing::Values("per_axis", "per_period"));

}  // namespace
}  // namespace edgestamp
