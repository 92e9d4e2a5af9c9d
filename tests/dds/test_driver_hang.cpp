// A card driver whose read() never returns (a host-paced driver blocked in its hardware): the
// card node cannot interrupt the read, but a stop must still end the node within its bound,
// with one line saying why and exit 1, and leave nothing in /dev/shm. Part of the serial
// test_node_processes.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using Clock = std::chrono::steady_clock;

TEST(DriverHang, AStopEndsACardBlockedInItsDriversReadWithinItsBoundAndExit1) {
  const test::TempDir dir;
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.card = std::string("  type: driver\n  driver: ") + EDGESTAMP_TEST_CARD_DRIVER +
           "\n  parameters: {mode: hang, bad_sample: 100}\n";
  c.estimators = {"naive"};
  const std::string config = dir.write("hang.yaml", test::dds_test_yaml(c));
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
  // Its shared-memory port segments (RTPS ports 7400 + 250 domain ...; the domain is this
  // test's alone) are removed on the way out.
  const int first = 7400 + 250 * c.domain_id;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_port", 0) != 0) continue;
    const int port = std::atoi(name.c_str() + 13);
    EXPECT_FALSE(port >= first && port < first + 250) << "left in /dev/shm: " << name;
  }
}

}  // namespace
}  // namespace edgestamp
