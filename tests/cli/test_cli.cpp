// Runs the installed-layout CLI as a user would, through the shell, and checks the exit code
// and what lands on stdout and stderr.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.hpp"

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
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.exit_code, 2) << "usage errors are CLI11's, not configuration errors";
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

}  // namespace
