// The DDS nodes end to end. Hermetic: a domain id of this process's own, shared memory or
// loopback only, no multicast.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "card_node.hpp"
#include "compare_runner.hpp"
#include "estimate_monitor.hpp"
#include "estimator_host.hpp"
#include "runtime_config.hpp"
#include "temp_dir.hpp"

extern char** environ;

namespace edgestamp {
namespace {

int unique_domain(int offset) { return 10 + static_cast<int>(::getpid() % 70) * 3 + offset; }

std::string config_text(int domain, const std::string& transport, double seconds) {
  return R"(
card:
  lines: 100
  duration_s: )" +
         std::to_string(seconds) + R"(
  errors: {seed: 5}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts0, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
dds:
  domain_id: )" +
         std::to_string(domain) + R"(
  transport: )" +
         transport + R"(
  events: {depth: 2500}
  estimates: {depth: 2500}
)";
}

class InProcess : public ::testing::TestWithParam<std::string> {};

TEST_P(InProcess, EveryBatchYieldsOneEstimatePerEstimatorInOrderAsCompareComputes) {
  const std::string yaml = config_text(unique_domain(GetParam() == "shm" ? 0 : 1), GetParam(), 2.0);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "test.yaml"));
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);

  std::mutex mutex;
  std::map<std::string, std::vector<msg::Estimate>> received;
  DdsContext subscriber_dds(config.dds, "test_subscriber", config.rate_hz);
  EstimateMonitor subscriber(subscriber_dds, false, [&](const msg::Estimate& e) {
    std::lock_guard<std::mutex> lock(mutex);
    received[e.estimator().data()].push_back(e);
  });
  DdsContext host_dds(config.dds, "test_host", config.rate_hz);
  EstimatorHost host(config, plugin, host_dds);
  DdsContext card_dds(config.dds, "test_card", config.rate_hz);
  CardNode card(config, card_dds);
  // Discovery is two-sided: a reader that has not matched the writer yet misses what the
  // writer sends in between, so both sides of both links must have matched.
  ASSERT_TRUE(card.wait_for_readers(1, 10.0));
  ASSERT_TRUE(host.wait_for_writers(1, 10.0));
  ASSERT_TRUE(host.wait_for_estimate_readers(1, 10.0));
  ASSERT_TRUE(subscriber.wait_for_writers(1, 10.0));

  const std::atomic<bool> never{false};
  const CardNodeStats stats = card.run(never, 0, true);  // paced at 1 kHz, as in a plant
  ASSERT_EQ(stats.batches, 2000u);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (subscriber.received() < 3 * stats.batches && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "test.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < reference.estimators.size(); ++i) {
    const auto& expected = reference.estimators[i].estimates;
    const auto& got = received[reference.estimators[i].name];
    ASSERT_EQ(got.size(), expected.size())
        << reference.estimators[i].name << ": first sequence "
        << (got.empty() ? 0 : got.front().source_sequence_number()) << ", last "
        << (got.empty() ? 0 : got.back().source_sequence_number());
    for (std::size_t k = 0; k < got.size(); ++k) {
      ASSERT_EQ(got[k].source_sequence_number(), k);  // in order, none lost, none twice
      ASSERT_EQ(got[k].velocity(), expected[k].velocity) << k;
      ASSERT_EQ(got[k].acceleration(), expected[k].acceleration) << k;
      ASSERT_EQ(got[k].position(), expected[k].position) << k;
      ASSERT_EQ(got[k].status(), expected[k].status) << k;
    }
  }
  const HostStats host_stats = host.stats();
  EXPECT_EQ(host_stats.estimates, 6000u);
  EXPECT_EQ(host_stats.missing_batches + host_stats.duplicates + host_stats.invalid_batches, 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, InProcess, ::testing::Values("shm", "intraprocess"));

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

std::size_t shm_entries() {
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    if (entry.path().filename().string().rfind("fastrtps", 0) == 0) ++n;
  }
  return n;
}

TEST(MultiProcess, CardHostAndSubscriberLoseNothingInFiveSecondsAtOneKilohertz) {
  const test::TempDir dir;
  const std::string config = dir.write("nodes.yaml", config_text(unique_domain(2), "shm", 3600.0));
  const std::size_t shm_before = shm_entries();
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
  EXPECT_EQ(shm_entries(), shm_before) << "a node left shared-memory segments behind";
}

}  // namespace
}  // namespace edgestamp
