// A card that goes silent: within a few periods the host republishes each of its axes' last
// estimates flagged STALE (not VALID), once, and resumes when batches come back.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/estimator.hpp"
#include "in_process_nodes.hpp"

namespace edgestamp {
namespace {

using Clock = std::chrono::steady_clock;

struct Received {
  msg::Estimate estimate;
  Clock::time_point at;
};

class Stale : public ::testing::TestWithParam<std::string> {};

TEST_P(Stale, ASilentCardGetsEachAxisFlaggedStaleOnceWithinAFewPeriods) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.duration_s = 60;
  c.seed.reset();  // an ideal encoder
  c.axes = "2";
  c.estimators = {"naive", "ts3"};
  c.samples = GetParam();
  c.stale_after_periods = 5;
  c.depth = 1000;
  const std::string yaml = test::dds_test_yaml(c);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  std::mutex mutex;
  std::map<std::pair<std::uint32_t, std::string>, std::vector<Received>> received;
  test::InProcessNodes nodes(config, plugin, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    received[{e.axis(), e.estimator().data()}].push_back({e, Clock::now()});
  });
  ASSERT_TRUE(nodes.matched());

  const std::atomic<bool> never{false};
  ASSERT_EQ(nodes.card.run(never, 300, true).periods, 300u);    // then silent, as if it had died
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // 60 x stale_after

  // Before our lock: with intraprocess delivery the host calls our callback (which
  // takes `mutex`) while it holds its own lock.
  const HostStats stats = nodes.host.stats();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(received.size(), 4u);  // 2 axes x 2 estimators
  for (const auto& [key, list] : received) {
    SCOPED_TRACE("axis " + std::to_string(key.first) + " " + key.second);
    // Every batch's estimate, then one stale estimate. A loaded machine may add a stale one
    // mid-run too (a batch later than the deadline), each followed by fresh estimates.
    std::size_t fresh = 0;
    for (const Received& r : list) {
      if ((r.estimate.status() & status::kStale) == 0) ++fresh;
    }
    ASSERT_EQ(fresh, 300u);
    ASSERT_GE(list.size(), 301u);
    const msg::Estimate& stale = list.back().estimate;
    const msg::Estimate& last = list[list.size() - 2].estimate;
    EXPECT_EQ(last.status() & status::kStale, 0u);
    EXPECT_EQ(last.source_sequence_number(), 299u);
    EXPECT_NE(stale.status() & status::kStale, 0u) << status::describe(stale.status());
    EXPECT_EQ(stale.status() & status::kValid, 0u);
    EXPECT_EQ(stale.source_sequence_number(), 299u);  // the last sample it stands for
    EXPECT_EQ(stale.velocity(), last.velocity());     // held, not invented
    EXPECT_EQ(stale.position(), last.position());
    // Stale after 5 ms, checked every 2.5 ms; a loaded machine adds a few ms at most.
    const double after_ms =
        std::chrono::duration<double, std::milli>(list.back().at - list[list.size() - 2].at)
            .count();
    // Only an upper bound: the host counts from when it took the last batch, and a
    // subscriber that lags (a sanitizer build) receives the last fresh estimate late.
    EXPECT_LT(after_ms, 100.0);
  }
  EXPECT_GE(stats.stale_axes, 2u);
  EXPECT_EQ(stats.stale_estimates, 2u * stats.stale_axes);
  EXPECT_EQ(stats.batches, 600u);
}

INSTANTIATE_TEST_SUITE_P(Layouts, Stale, ::testing::Values("per_axis", "per_period"));

}  // namespace
}  // namespace edgestamp
