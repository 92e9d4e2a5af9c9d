// dds.profile: low_latency (issue 18): best-effort topics on data-sharing with loaned samples.
// When the machine keeps up, nothing is lost, every estimate is what compare computes, no
// loan is refused (a reader that kept its loans would exhaust the writer's pool), and the
// nodes leave nothing in /dev/shm.
#include <gtest/gtest.h>

#include <string>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/dds_settings.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "expect_error.hpp"
#include "in_process_nodes.hpp"
#include "shm_segments.hpp"

namespace edgestamp {
namespace {

DdsSettings dds(const std::string& text) {
  return read_dds_settings(ConfigNode::from_string(text, "test.yaml"));
}

TEST(LowLatencyProfile, IsBestEffortOnLoanedSamplesAndTheConfigsOwnKeysWin) {
  const DdsSettings fast = dds("profile: low_latency");
  EXPECT_EQ(fast.profile, DdsProfile::kLowLatency);
  EXPECT_FALSE(fast.events.reliable);
  EXPECT_FALSE(fast.estimates.reliable);
  EXPECT_TRUE(fast.zero_copy);
  EXPECT_EQ(fast.reader, ReaderWakeup::kListener);  // measured faster here (docs/runtime.md)
  EXPECT_EQ(fast.events.depth, 16);                 // what the profile does not set stays

  // Frames hold sequences: no loans, but still best-effort.
  const DdsSettings frames = dds("profile: low_latency\nsamples: per_period");
  EXPECT_FALSE(frames.zero_copy);
  EXPECT_FALSE(frames.events.reliable);

  const DdsSettings own =
      dds("profile: low_latency\nevents: {reliability: reliable, depth: 64}\nreader: waitset\n"
          "zero_copy: false");
  EXPECT_TRUE(own.events.reliable);
  EXPECT_EQ(own.events.depth, 64);
  EXPECT_FALSE(own.estimates.reliable);
  EXPECT_FALSE(own.zero_copy);
  EXPECT_EQ(own.reader, ReaderWakeup::kWaitSet);

  const DdsSettings plain = dds("reader: waitset");
  EXPECT_EQ(plain.profile, DdsProfile::kDefault);
  EXPECT_TRUE(plain.events.reliable);
  EXPECT_EQ(plain.reader, ReaderWakeup::kWaitSet);
  EXPECT_EQ(read_dds_settings(std::nullopt).reader, ReaderWakeup::kListener);

  const std::string message = test::error_message([] { dds("profile: fastest"); });
  EXPECT_NE(message.find("profile"), std::string::npos) << message;
  EXPECT_NE(message.find("low_latency"), std::string::npos) << message;
  EXPECT_NE(message.find("fastest"), std::string::npos) << message;
}

// Both reader wake-ups of the host: Fast DDS's listener, and a waitset thread of its own.
class LowLatency : public ::testing::TestWithParam<std::string> {};

TEST_P(LowLatency, DeliversEveryEstimateAsCompareComputesWithoutARefusedLoanAndLeavesNoSegment) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.transport = "shm";
  c.duration_s = 1.0;
  // Best-effort repairs nothing: the history (keyless: for the whole topic) holds the whole
  // run (1000 batches, 3000 estimates), so that only a lost sample, never a reader slowed by
  // a sanitizer, could make one missing. With 512 the sanitizer run lost 28 of 1000. A loan
  // kept by a reader shows as its segment left behind (checked below).
  c.depth = 4000;
  c.dds_extra = "  profile: low_latency\n  reader: " + GetParam() + "\n";
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  ASSERT_FALSE(config.dds.events.reliable);
  ASSERT_TRUE(config.dds.zero_copy);
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  {
    test::FreshEstimates received;
    test::InProcessNodes nodes(config, plugin, received.callback());
    ASSERT_TRUE(nodes.matched());
    const CardNodeStats card = test::run_card_and_wait(nodes, 3);
    ASSERT_EQ(card.batches, 1000u);

    const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
    const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
    test::expect_same_as_compare(received.of_axis(0), reference);
    const HostStats host = nodes.host.stats();
    EXPECT_EQ(host.estimates, 3000u);
    EXPECT_EQ(host.missing_batches + host.duplicates + host.invalid_batches, 0u);
    // Every loan the writers took was written or discarded: none was refused.
    EXPECT_EQ(card.loans_refused, 0u);
    EXPECT_EQ(host.loans_refused, 0u);
    EXPECT_FALSE(test::own_datasharing_segments().empty()) << "the check below can see a pool";
  }
  EXPECT_TRUE(test::own_datasharing_segments().empty()) << test::own_datasharing_segments().front();
}

INSTANTIATE_TEST_SUITE_P(Reader, LowLatency, ::testing::Values("listener", "waitset"));

}  // namespace
}  // namespace edgestamp
