// Runs the installed-layout CLI as a user would, through the shell, and checks the exit code
// and what lands on stdout and stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// stdout through the pipe, stderr through a file, so the two can be checked separately.
CliResult run_cli(const std::string& arguments) {
  std::string pattern = std::filesystem::temp_directory_path() / "edgestamp_cli_XXXXXX";
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    ADD_FAILURE() << "mkstemp failed";
    return {};
  }
  ::close(fd);
  const std::string command =
      shell_quoted(EDGESTAMP_CLI_PATH) + " " + arguments + " 2>" + shell_quoted(pattern);

  CliResult run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "popen failed: " << command;
    return {};
  }
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = read_file(pattern);
  std::filesystem::remove(pattern);
  return run;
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

}  // namespace
