// Old data is never published as fresh (issue 14, item 5): a card process stopped (SIGSTOP)
// and continued does not replay its backlog, and whatever it does publish late the host flags
// LATE. Real processes, since only a stopped process shows it. Part of the serial
// test_node_processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::slurp;
using test::wait_until;

using Clock = std::chrono::steady_clock;

struct Received {
  std::string estimator;
  std::uint64_t sequence;
  std::uint32_t status;
  double instant_ns;  // sample_time_s: since the card's sample 0
  long long publish_ns;
};

// "3000 periods" -> 3000 from a node's stats line; -1 if absent.
long long number_before(const std::string& text, const std::string& what) {
  for (std::size_t at = text.find(" " + what); at != std::string::npos;
       at = text.find(" " + what, at + 1)) {
    std::size_t begin = at;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(text[begin - 1])) != 0) --begin;
    if (begin < at) return std::stoll(text.substr(begin, at - begin));
  }
  return -1;
}

TEST(CardStopped, ItSkipsItsBacklogAsAGapAndNothingOldIsPublishedUnflagged) {
  const test::TempDir dir;
  test::DdsTestConfig c;  // one axis, 1 kHz, shm, stale after 2 periods, depth 16
  c.domain_id = test::unique_domain_id();
  c.estimators = {"naive", "ts3"};
  c.topic_prefix = "late" + std::to_string(::getpid()) + "/";
  const std::string yaml = test::dds_test_yaml(c);
  const std::string config_path = dir.write("late.yaml", yaml);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "late.yaml"));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };

  std::mutex mutex;
  std::vector<Received> received;
  DdsContext subscriber_dds(config.dds, "test_late_subscriber", config.rate_hz);
  EstimateMonitor subscriber(subscriber_dds, false, [&](const msg::Estimate& e) {
    const std::lock_guard<std::mutex> lock(mutex);
    received.push_back({e.estimator().data(), e.source_sequence_number(), e.status(),
                        e.sample_time_s() * 1e9, e.source_publish_time_ns()});
  });
  const auto count = [&] {
    const std::lock_guard<std::mutex> lock(mutex);
    return received.size();
  };
  test::ChildProcess host({cli, "host", config_path, "--seconds", "30"}, path("host.out"),
                          path("host.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(subscriber.wait_for_writers(1, 20.0)) << host.err();
  test::ChildProcess card({cli, "card", config_path, "--seconds", "3", "--wait-for-readers", "1"},
                          path("card.out"), path("card.err"));
  ASSERT_TRUE(card.started());
  ASSERT_TRUE(wait_until(20.0, [&] { return count() >= 2 * 500; })) << card.err();

  // The stall: 0.8 s = 800 periods, 50 times the events history the card may still publish.
  card.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  card.signal(SIGCONT);
  EXPECT_EQ(card.wait(), 0) << card.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last estimates
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();

  // The card skipped the stall instead of replaying it, and said so: 3000 periods in all, a
  // batch for each but the missed ones.
  const std::string card_report = slurp(path("card.err"));
  const long long periods = number_before(card_report, "periods,");
  const long long batches = number_before(card_report, "batches,");
  const long long missed = number_before(card_report, "missed periods");
  EXPECT_GE(missed, 500) << card_report;
  EXPECT_EQ(periods, 3000) << card_report;
  EXPECT_EQ(batches + missed, 3000) << card_report;
  const std::string host_report = slurp(path("host.err"));
  EXPECT_GE(number_before(host_report, "missing"), missed) << host_report;

  const std::lock_guard<std::mutex> lock(mutex);
  ASSERT_FALSE(received.empty());
  // The card's sample 0 on its steady clock (one machine: the test's too): its earliest
  // publish stamp less that sample's instant. Every sample's instant follows from it.
  double epoch_ns = std::numeric_limits<double>::max();
  for (const Received& r : received) {
    epoch_ns = std::min(epoch_ns, static_cast<double>(r.publish_ns) - r.instant_ns);
  }
  const double stale_ns = 2e6;  // dds.stale_after_periods (2) at 1 kHz
  std::map<std::string, std::size_t> gaps, late_on_card, flagged_late;
  for (const Received& r : received) {
    if ((r.status & status::kSequenceGap) != 0) ++gaps[r.estimator];
    if ((r.status & status::kLate) != 0) ++flagged_late[r.estimator];
    if ((r.status & status::kStale) != 0) continue;  // a republication: old by definition
    // Published this long after its instant: the host took it at least that old, less what
    // its own estimate of the card's sample 0 may lag this one (it knows only the batches
    // so far, and forgives 100 ppm of drift): 5 ms covers a slow first batch on a loaded
    // machine.
    const double late_ns = static_cast<double>(r.publish_ns) - epoch_ns - r.instant_ns;
    if (late_ns <= stale_ns + 5e6) continue;
    ++late_on_card[r.estimator];
    EXPECT_NE(r.status & status::kLate, 0u)
        << r.estimator << " seq " << r.sequence << " published " << late_ns / 1e6
        << " ms after its instant as " << status::describe(r.status);
    EXPECT_EQ(r.status & status::kValid, 0u) << r.estimator << " seq " << r.sequence;
  }
  for (const std::string name : {"naive", "ts3"}) {
    SCOPED_TRACE(name);
    EXPECT_GE(gaps[name], 1u) << "the skipped periods show as SEQUENCE_GAP";
    // What the card still published of its backlog: at most its history depth (16) per stall,
    // far less than it skipped (a loaded machine stalls it a few more times, 16 each).
    EXPECT_LT(static_cast<long long>(late_on_card[name]), missed / 2);
    EXPECT_GE(flagged_late[name], late_on_card[name]);
  }
  EXPECT_GE(number_before(host_report, "late"), 1) << host_report;
}

}  // namespace
}  // namespace edgestamp
