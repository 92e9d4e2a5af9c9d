// The nodes as separate processes, as they run in a plant: card, host and a subscriber, and
// how they stop. Runs serially (RUN_SERIAL): seconds of real time at 1 kHz want the machine
// to themselves.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::slurp;

// Shared-memory port segments of one domain (RTPS ports 7400 + 250 domain ...): they exist
// while any participant of the domain runs, so none may be left once all have exited.
// Other segments cannot be told apart from those of other programs on the machine.
std::size_t shm_port_segments(int domain) {
  const int first = 7400 + 250 * domain;
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_port", 0) != 0) continue;
    const int port = std::atoi(name.c_str() + 13);
    if (port >= first && port < first + 250) ++n;
  }
  return n;
}

TEST(MultiProcess, CardHostAndSubscriberLoseNothingInFiveSecondsAtOneKilohertz) {
  const test::TempDir dir;
  test::DdsTestConfig nodes;  // one axis, naive, ts0 and ts3, over shared memory
  nodes.domain_id = test::unique_domain_id();
  // A card skips periods it wakes more than the events depth late for (16 ms by default; a
  // loaded CI machine stalls it that long): with 1 s of history it publishes them all.
  nodes.depth = 1000;
  const std::size_t segments_before = shm_port_segments(nodes.domain_id);
  const std::string config = dir.write("nodes.yaml", test::dds_test_yaml(nodes));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };

  test::ChildProcess host({cli, "host", config, "--seconds", "10"}, path("host.out"),
                          path("host.err"));
  test::ChildProcess echo({cli, "echo", config, "--seconds", "10"}, path("echo.out"),
                          path("echo.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(echo.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // discovery
  test::ChildProcess card({cli, "card", config, "--seconds", "5", "--wait-for-readers", "1"},
                          path("card.out"), path("card.err"));
  ASSERT_TRUE(card.started());
  EXPECT_EQ(card.wait(), 0) << card.err();
  // Stop the others the way an operator does; they must exit cleanly.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  host.signal(SIGINT);
  echo.signal(SIGTERM);
  EXPECT_EQ(host.wait(), 0) << host.err();
  EXPECT_EQ(echo.wait(), 0) << echo.err();

  EXPECT_NE(slurp(path("card.err")).find("card: 5000 periods, 5000 batches"), std::string::npos)
      << slurp(path("card.err"));
  const std::string host_report = slurp(path("host.err"));
  EXPECT_NE(host_report.find("5000 batches, 15000 estimates, 0 invalid, 0 missing, 0 duplicate"),
            std::string::npos)
      << host_report;

  std::map<std::string, std::vector<unsigned long long>> sequences;
  std::istringstream lines(slurp(path("echo.out")));
  for (std::string line; std::getline(lines, line);) {
    // A deadline missed on a loaded machine (and the card's exit) republishes the last
    // estimates flagged STALE: not new samples, so not part of the sequence.
    if (line.find("STALE") != std::string::npos) continue;
    std::istringstream fields(line);
    std::string word, name, seq_word;
    unsigned axis = 0;
    unsigned long long seq = 0;
    fields >> word >> axis >> name >> seq_word >> seq;
    sequences[name].push_back(seq);
  }
  ASSERT_EQ(sequences.size(), 3u);
  for (const auto& [name, seqs] : sequences) {
    ASSERT_EQ(seqs.size(), 5000u) << name;
    for (std::size_t k = 0; k < seqs.size(); ++k) ASSERT_EQ(seqs[k], k) << name;
  }
  // Another program on this domain (a developer's run) would own segments of its own.
  EXPECT_LE(shm_port_segments(nodes.domain_id), segments_before)
      << "a node left shared memory behind";
}

using Clock = std::chrono::steady_clock;

// Names of the files of /dev/shm that process `pid` has open (lock files) or mapped
// (segments, port queues, semaphores): while it runs, every Fast DDS file it uses.
std::set<std::string> shm_files_of(pid_t pid) {
  std::set<std::string> names;
  const auto note = [&](const std::string& text) {
    const std::size_t at = text.find("/dev/shm/");
    if (at == std::string::npos) return;
    const std::string name = text.substr(at + 9);
    if (name.find(' ') == std::string::npos) names.insert(name);  // not " (deleted)"
  };
  const std::filesystem::path proc = "/proc/" + std::to_string(pid);
  std::error_code ec;
  for (const auto& fd : std::filesystem::directory_iterator(proc / "fd", ec)) {
    std::error_code link_ec;
    note(std::filesystem::read_symlink(fd.path(), link_ec).string());
  }
  std::ifstream maps(proc / "maps");
  for (std::string line; std::getline(maps, line);) note(line);
  return names;
}

std::set<std::string> shm_files() {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

// The files of `used` still in /dev/shm that were not there `before` the nodes started (a
// killed node of an earlier test on the same domain leaves port queues our nodes then use).
std::vector<std::string> left_behind(const std::set<std::string>& used,
                                     const std::set<std::string>& before) {
  std::vector<std::string> left;
  for (const std::string& name : used) {
    std::error_code ec;
    if (before.count(name) == 0 && std::filesystem::exists("/dev/shm/" + name, ec)) {
      left.push_back(name);
    }
  }
  return left;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += " " + name;
  return text;
}

// Waits up to `limit_s` for the child to exit; then kills it (a hang must not hang the
// suite). Returns its exit code and sets how long it took.
int wait_within(test::ChildProcess& child, double limit_s, double& took_s) {
  const auto start = Clock::now();
  while (child.running() && std::chrono::duration<double>(Clock::now() - start).count() < limit_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  took_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (child.running()) child.signal(SIGKILL);
  return child.wait();
}

// Until `child` has Fast DDS files in /dev/shm open (its participant exists), at most 30 s
// (1024 axes take seconds to configure).
bool wait_for_participant(pid_t child) {
  const auto until = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < until) {
    for (const std::string& name : shm_files_of(child)) {
      if (name.rfind("fastrtps_", 0) == 0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// issue 14 item 6: a 1024-axis per_axis card and host; SIGTERM to the card while its host,
// stopped (SIGSTOP), acknowledges nothing, then to the host. Before, the card printed its
// statistics and then hung in Fast DDS's teardown, for 40 s to minutes (4 of 10 runs of this
// sequence: ~StatefulWriter against a periodic heartbeat, DdsContext::~DdsContext says how);
// killed then, it left its files in /dev/shm. Now both exit 0 within the bound, the teardown
// itself well inside its 5 s deadline (no warning), and none of their files is left.
TEST(MultiProcess, A1024AxisCardAndHostStopWithinTheBoundOnSigtermLeavingNoSharedMemory) {
  const test::TempDir dir;
  test::DdsTestConfig nodes;
  nodes.domain_id = test::unique_domain_id();
  nodes.axes = "1024";
  nodes.estimators = {"naive"};
  const std::string config = dir.write("nodes.yaml", test::dds_test_yaml(nodes));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };
  const std::set<std::string> before = shm_files();

  test::ChildProcess host({cli, "host", config}, path("host.out"), path("host.err"));
  test::ChildProcess card({cli, "card", config}, path("card.out"), path("card.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(card.started());
  ASSERT_TRUE(wait_for_participant(host.pid())) << host.err();
  ASSERT_TRUE(wait_for_participant(card.pid())) << card.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // discovery, batches flowing
  std::set<std::string> used = shm_files_of(host.pid());
  used.merge(shm_files_of(card.pid()));

  host.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  card.signal(SIGTERM);
  double card_s = 0.0, host_s = 0.0;
  EXPECT_EQ(wait_within(card, 60.0, card_s), 0) << card.err();
  host.signal(SIGCONT);
  host.signal(SIGTERM);
  EXPECT_EQ(wait_within(host, 60.0, host_s), 0) << host.err();
  EXPECT_LT(card_s, 10.0) << card.err();
  EXPECT_LT(host_s, 10.0) << host.err();
  EXPECT_NE(card.err().find("card: "), std::string::npos) << card.err();
  EXPECT_NE(host.err().find("host: "), std::string::npos) << host.err();
  EXPECT_EQ(card.err().find("teardown took longer"), std::string::npos) << card.err();
  EXPECT_EQ(host.err().find("teardown took longer"), std::string::npos) << host.err();
  EXPECT_GT(used.size(), 4u) << "the nodes used no shared memory?";
  EXPECT_EQ(joined(left_behind(used, before)), "");
}

// SIGHUP (a closed terminal, a supervisor) stops a node as SIGTERM does: its statistics, exit
// 0, nothing left in /dev/shm. Before, it was the default action: killed (exit 129).
TEST(MultiProcess, SighupStopsAHostAsCleanlyAsSigterm) {
  const test::TempDir dir;
  test::DdsTestConfig nodes;
  nodes.domain_id = test::unique_domain_id();
  const std::string config = dir.write("nodes.yaml", test::dds_test_yaml(nodes));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };
  const std::set<std::string> before = shm_files();

  test::ChildProcess host({cli, "host", config}, path("host.out"), path("host.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(wait_for_participant(host.pid())) << host.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // its entities too
  const std::set<std::string> used = shm_files_of(host.pid());
  host.signal(SIGHUP);
  double took_s = 0.0;
  EXPECT_EQ(wait_within(host, 30.0, took_s), 0) << host.err();
  EXPECT_NE(host.err().find("host: 0 batches"), std::string::npos) << host.err();
  EXPECT_EQ(joined(left_behind(used, before)), "");
}

// The deadline itself (--teardown-timeout, here far too short for any teardown): the host
// exits 0 all the same, says so, and removes what its teardown would have: its segments and
// port queues, and the card's queue it still had mapped. The card stopped first, normally.
TEST(MultiProcess, ATeardownPastItsDeadlineExitsZeroAndLeavesNoSharedMemory) {
  const test::TempDir dir;
  test::DdsTestConfig nodes;
  nodes.domain_id = test::unique_domain_id();
  nodes.axes = "64";
  nodes.estimators = {"naive"};
  const std::string config = dir.write("nodes.yaml", test::dds_test_yaml(nodes));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };
  const std::set<std::string> before = shm_files();

  test::ChildProcess host({cli, "host", config, "--teardown-timeout", "0.000001"}, path("host.out"),
                          path("host.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(wait_for_participant(host.pid())) << host.err();
  test::ChildProcess card({cli, "card", config, "--seconds", "1", "--wait-for-readers", "1"},
                          path("card.out"), path("card.err"));
  ASSERT_TRUE(card.started());
  ASSERT_TRUE(wait_for_participant(card.pid())) << card.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::set<std::string> used = shm_files_of(host.pid());
  used.merge(shm_files_of(card.pid()));
  double took_s = 0.0;
  EXPECT_EQ(wait_within(card, 30.0, took_s), 0) << card.err();
  EXPECT_NE(card.err().find("card: "), std::string::npos) << card.err();
  host.signal(SIGTERM);
  EXPECT_EQ(wait_within(host, 30.0, took_s), 0) << host.err();
  EXPECT_NE(host.err().find("host: "), std::string::npos) << host.err();
  EXPECT_NE(host.err().find("edgestamp: warning: Fast DDS teardown took longer than 1e-06 s; "
                            "exiting without it"),
            std::string::npos)
      << host.err();
  EXPECT_EQ(joined(left_behind(used, before)), "");
}

}  // namespace
}  // namespace edgestamp
