// A card driver whose read() never returns (a host-paced driver blocked in its hardware): the
// card node cannot interrupt the read, but a stop must still end the node within its bound,
// with one line saying why and exit 1, and leave nothing in /dev/shm. Part of the serial
// test_node_processes.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using Clock = std::chrono::steady_clock;

// The /dev/shm port segments of `domain`'s RTPS ports (7400 + 250 domain, 250 of them).
std::set<std::string> port_segments(int domain) {
  const int first = 7400 + 250 * domain;
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_port", 0) != 0) continue;
    const int port = std::atoi(name.c_str() + 13);
    if (port >= first && port < first + 250) names.insert(name);
  }
  return names;
}

TEST(DriverHang, AStopEndsACardBlockedInItsDriversReadWithinItsBoundAndExit1) {
  const test::TempDir dir;
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.card = std::string("  type: driver\n  driver: ") + EDGESTAMP_TEST_CARD_DRIVER +
           "\n  parameters: {mode: hang, bad_sample: 100}\n";
  c.estimators = {"naive"};
  const std::string config = dir.write("hang.yaml", test::dds_test_yaml(c));
  // A domain id is this process's alone while it runs, but an earlier test process may have
  // had it and left port segments on purpose (a SIGKILLed node's): only new ones are the card's.
  const std::set<std::string> before = port_segments(c.domain_id);
  test::ChildProcess card({EDGESTAMP_CLI_PATH, "card", config, "--teardown-timeout", "1"},
                          (dir.path() / "out.txt").string(), (dir.path() / "err.txt").string());
  ASSERT_TRUE(card.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // 100 samples, then the hang
  ASSERT_TRUE(card.running()) << card.err();
  const auto asked = Clock::now();
  card.signal(SIGTERM);
  ASSERT_TRUE(test::wait_until(10.0, [&] { return !card.running(); }))
      << "the card node still runs 10 s after SIGTERM";
  // The bound is --teardown-timeout after the stop request (plus the clean-up).
  EXPECT_LT(Clock::now() - asked, std::chrono::seconds(4));
  EXPECT_EQ(card.wait(), 1) << card.err();
  const std::string err = card.err();
  EXPECT_NE(err.find("edgestamp: error: the card did not return within 1 s of the stop (a "
                     "card driver's read() that does not return); exiting without teardown"),
            std::string::npos)
      << err;
  // Its shared-memory port segments (RTPS ports 7400 + 250 domain ...) are removed on the way
  // out: none is left that was not there before it started.
  for (const std::string& name : port_segments(c.domain_id)) {
    EXPECT_EQ(before.count(name), 1u) << "left in /dev/shm: " << name;
  }
}

}  // namespace
}  // namespace edgestamp
