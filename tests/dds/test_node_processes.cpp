// The nodes as separate processes, as they run in a plant: card, host and a subscriber.
// Runs serially (RUN_SERIAL): five seconds of real time at 1 kHz want the machine to itself.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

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

}  // namespace
}  // namespace edgestamp
