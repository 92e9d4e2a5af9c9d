// The nodes as separate processes, as they run in a plant: card, host and a subscriber.
// Runs serially (RUN_SERIAL): five seconds of real time at 1 kHz want the machine to itself.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "temp_dir.hpp"

extern char** environ;

namespace edgestamp {
namespace {

int unique_domain() { return 10 + static_cast<int>(::getpid() % 70) * 3 + 2; }

std::string config_text(int domain) {
  return R"(
card:
  lines: 100
  duration_s: 3600
  errors: {seed: 5}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts0, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
dds:
  domain_id: )" +
         std::to_string(domain) + R"(
  transport: shm
)";
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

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
  const std::size_t segments_before = shm_port_segments(unique_domain());
  const std::string config = dir.write("nodes.yaml", config_text(unique_domain()));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };

  const pid_t host =
      spawn({cli, "host", config, "--seconds", "10"}, path("host.out"), path("host.err"));
  const pid_t echo =
      spawn({cli, "echo", config, "--seconds", "10"}, path("echo.out"), path("echo.err"));
  ASSERT_GT(host, 0);
  ASSERT_GT(echo, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // discovery
  const pid_t card = spawn({cli, "card", config, "--seconds", "5", "--wait-for-readers", "1"},
                           path("card.out"), path("card.err"));
  ASSERT_GT(card, 0);
  EXPECT_EQ(wait_exit(card), 0) << slurp(path("card.err"));
  // Stop the others the way an operator does; they must exit cleanly.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(host, SIGINT);
  ::kill(echo, SIGTERM);
  EXPECT_EQ(wait_exit(host), 0) << slurp(path("host.err"));
  EXPECT_EQ(wait_exit(echo), 0) << slurp(path("echo.err"));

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
  EXPECT_LE(shm_port_segments(unique_domain()), segments_before)
      << "a node left shared memory behind";
}

}  // namespace
}  // namespace edgestamp
