// Runs the installed-layout CLI as a user would, through the shell, and checks the exit code
// and what lands on stdout and stderr.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace {

using edgestamp::test::shell_quoted;
using CliResult = edgestamp::test::CliRun;

CliResult run_cli(const std::string& arguments) {
  return edgestamp::test::run_cli(EDGESTAMP_CLI_PATH, arguments);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(Cli, PluginsListsTheStrategies) {
  const CliResult run = run_cli("plugins " + shell_quoted(EDGESTAMP_PLUGIN_PATH));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find(EDGESTAMP_PLUGIN_PATH), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("time_stamping"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("naive_difference"), std::string::npos) << run.out;
  // The host's keys are listed too: calibration_file is no longer the plugin's.
  EXPECT_NE(run.out.find("calibration_file"), std::string::npos) << run.out;
  EXPECT_EQ(run.err, "");
}

TEST(Cli, PluginsListsACardDriversParametersAndTheHostsKeys) {
  const CliResult run = run_cli("plugins " + shell_quoted(EDGESTAMP_CARD_LINUX_COUNTER));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("card driver  linux_counter"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("counts_per_rev"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("paced_by"), std::string::npos) << run.out;
  // A file that is neither: the estimator plugin's refusal, one line.
  const CliResult neither = run_cli("plugins " + shell_quoted(EDGESTAMP_TEST_NOT_A_PLUGIN));
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_NE(neither.err.find("not an edgestamp plugin"), std::string::npos) << neither.err;
}

TEST(Cli, PluginsFindsThePluginNextToItself) {
  ::unsetenv("EDGESTAMP_PLUGIN");  // popen's shell inherits this process's environment
  const CliResult run = run_cli("plugins");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("time_stamping"), std::string::npos) << run.out;
}

TEST(Cli, MissingPluginIsOneErrorLine) {
  const CliResult run = run_cli("plugins /nonexistent.so");
  EXPECT_EQ(run.exit_code, 2);
  const std::vector<std::string> lines = lines_of(run.err);
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines[0].rfind("edgestamp: error:", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("/nonexistent.so"), std::string::npos) << lines[0];
}

TEST(Cli, WrongAbiPluginIsRefused) {
  const CliResult run = run_cli("plugins " + shell_quoted(EDGESTAMP_TEST_WRONG_ABI));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("999"), std::string::npos) << run.err;
}

TEST(Cli, SubcommandIsRequired) {
  const CliResult run = run_cli("");
  // A usage error like any other (issue 16): exit 2, not CLI11's own code (106).
  EXPECT_EQ(run.exit_code, 2) << run.err;
}

// The demo creates estimators from --estimator specs through the plugin: a user's mistake
// there must be one line naming the estimator, the key and the range, and exit code 2.
TEST(Cli, DemoRefusesAnInvalidParameterWithOneLine) {
  const CliResult run = run_cli("demo --seconds 2 --estimator 'fast=time_stamping:events=2'");
  EXPECT_EQ(run.exit_code, 2);
  const std::vector<std::string> lines = lines_of(run.err);
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_NE(lines[0].find("'fast'"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("'events'"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("[3, 64]"), std::string::npos) << lines[0];
  EXPECT_EQ(run.out, "") << "nothing runs before every estimator is configured";
}

TEST(Cli, DemoRefusesAnUnknownStrategyListingTheKnownOnes) {
  const CliResult run = run_cli("demo --seconds 2 --estimator k=kalman");
  EXPECT_EQ(run.exit_code, 2);
  ASSERT_EQ(lines_of(run.err).size(), 1u) << run.err;
  EXPECT_NE(run.err.find("'kalman'"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("naive_difference, time_stamping"), std::string::npos) << run.err;
}

TEST(Cli, DemoShowsTimeStampingFarAheadOfNaiveDifferencing) {
  const CliResult run = run_cli(
      "demo --seconds 3 --estimator n=naive_difference --estimator 't=time_stamping:skip=0'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The last column is the RMS velocity error of the first estimator over this one's.
  const std::vector<std::string> lines = lines_of(run.out);
  ASSERT_GE(lines.size(), 2u);
  const std::string& last = lines.back();
  ASSERT_EQ(last.rfind("t ", 0), 0u) << run.out;
  const double ratio = std::stod(last.substr(last.find_last_of(' ') + 1));
  EXPECT_GT(ratio, 10.0) << run.out;
}

// issue 14 item 8: a numeric option's value that is not a number the option can take (NaN,
// infinity, negative, zero where zero means nothing, beyond the type) is refused before
// anything runs: one line naming the option and the value, exit 2. Before, CLI11's Range and
// PositiveNumber let nan (and PositiveNumber inf) through and `--seconds -1`, `nan`, `inf`
// or `0` were silently taken as "no limit"; `--count -1` became 2^64 - 1. The config file
// need not exist: options are checked first.
TEST(Cli, EveryNumericOptionRefusesNanInfinityNegativeAndZeroWithOneLine) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"host x.yaml", "--seconds -1"},
      {"host x.yaml", "--seconds nan"},
      {"host x.yaml", "--seconds inf"},
      {"host x.yaml", "--seconds 0"},
      {"card x.yaml", "--seconds nan"},
      {"run x.yaml", "--seconds 0"},
      {"echo", "--seconds -1"},
      {"monitor", "--seconds inf"},
      {"card x.yaml", "--wait-for-readers -1"},
      {"card x.yaml", "--wait-timeout nan"},
      {"echo", "--count -1"},
      {"echo", "--count 0"},
      {"echo", "--axis -1"},
      {"host x.yaml", "--domain nan"},
      {"host x.yaml", "--cpu 1.5"},
      {"host x.yaml", "--fifo inf"},
      {"host x.yaml", "--teardown-timeout 0"},
      {"demo", "--seconds nan"},
      {"demo", "--amplitude inf"},
      {"demo", "--frequency nan"},
      {"demo", "--lines -5"},
      {"latency", "--rate nan"},
      {"latency", "--timeout inf"},
      {"latency", "--warmup -1"},
      {"latency", "--samples 0"},
      {"scale", "--rate 1000,nan"},
      {"scale", "--seconds inf"},
      {"scale", "--allow-miss nan"},
      {"scale", "--axes 0"},
      {"scale", "--warmup -1"},
      {"scale", "--card-cpu -2"},
  };
  for (const auto& [command, option] : cases) {
    const CliResult run = run_cli(command + " " + option);
    const std::string name = option.substr(0, option.find(' '));
    const std::string value = option.substr(option.find(' ') + 1);
    EXPECT_EQ(run.exit_code, 2) << command << " " << option << "\n" << run.err;
    const std::vector<std::string> lines = lines_of(run.err);
    ASSERT_EQ(lines.size(), 1u) << command << " " << option << "\n" << run.err;
    EXPECT_EQ(lines[0].rfind("edgestamp: error: " + name + ": '", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(value.substr(value.find(',') + 1)), std::string::npos) << lines[0];
    EXPECT_EQ(run.out, "") << command << " " << option;
  }
}

// What the numeric options do take: the largest --seconds, and 0 readers (do not wait).
TEST(Cli, NumericOptionsTakeTheirWholeRange) {
  const CliResult run = run_cli("demo --seconds 3600 --amplitude 1e-3 --lines 1 --help");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const CliResult card = run_cli("card x.yaml --wait-for-readers 0 --seconds 1e9 --help");
  EXPECT_EQ(card.exit_code, 0) << card.err;
}

// A card's --wait-for-readers that ends without its readers says how long it waited and what
// the limit was; before, it said "within 30 s" whatever happened, and had no other limit.
TEST(Cli, LatencyPrintsItsWholeDescriptionOnItsOwnLine) {
  // --repeat and --profile made the description longer than the line buffer it was printed
  // into: it was cut and ran into the table's header.
  const CliResult run = run_cli(
      "latency --samples 20 --warmup 1000 --block 10 --rate 0 --repeat 10 "
      "--profile low_latency --transport intraprocess --domain " +
      std::to_string(edgestamp::test::unique_domain_id()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::istringstream lines(run.out);
  std::string description;
  std::string header;
  std::getline(lines, description);
  std::getline(lines, header);
  EXPECT_EQ(description.rfind("latency [us]: ", 0), 0u) << description;
  EXPECT_NE(description.find("raw-low_latency, low_latency; all of it 10 times in a row on the "
                             "same participants"),
            std::string::npos)
      << description;
  EXPECT_EQ(header.rfind("path", 0), 0u) << header;
}

TEST(Cli, WaitForReadersSaysHowLongItWaitedAndTheLimit) {
  const edgestamp::test::TempDir dir;
  edgestamp::test::DdsTestConfig nodes;
  nodes.domain_id = edgestamp::test::unique_domain_id();
  const std::string config = dir.write("nodes.yaml", edgestamp::test::dds_test_yaml(nodes));
  const CliResult run = run_cli("card " + shell_quoted(config) +
                                " --wait-for-readers 1 --wait-timeout 1 --seconds 0.05");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("edgestamp: warning: fewer than 1 readers matched in 1."),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("(the limit; --wait-timeout 1 s)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("card: 50 periods"), std::string::npos) << run.err;
}

// ... and a wait that a signal ends is a clean stop: at once, with the time it really waited
// and the limit it had. Before, SIGINT during the wait killed the card (no handler yet).
TEST(Cli, AWaitForReadersStoppedBySigintSaysSoAndExitsZero) {
  const edgestamp::test::TempDir dir;
  edgestamp::test::DdsTestConfig nodes;
  nodes.domain_id = edgestamp::test::unique_domain_id();
  const std::string config = dir.write("nodes.yaml", edgestamp::test::dds_test_yaml(nodes));
  const std::string out = (dir.path() / "card.out").string();
  const std::string err = (dir.path() / "card.err").string();
  edgestamp::test::ChildProcess card(
      {EDGESTAMP_CLI_PATH, "card", config, "--wait-for-readers", "1"}, out, err);
  ASSERT_TRUE(card.started());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  card.signal(SIGINT);
  const auto signalled = std::chrono::steady_clock::now();
  EXPECT_EQ(card.wait(), 0) << card.err();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count(),
            10.0);
  const std::string text = card.err();
  EXPECT_NE(text.find("edgestamp: warning: fewer than 1 readers matched in "), std::string::npos)
      << text;
  EXPECT_NE(text.find("(stopped by a signal; --wait-timeout 30 s)"), std::string::npos) << text;
  EXPECT_EQ(text.find("in 30"), std::string::npos) << text;
  EXPECT_NE(text.find("card: 0 periods"), std::string::npos) << text;
}

}  // namespace
