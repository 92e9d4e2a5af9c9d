// Runs the edgestamp CLI (EDGESTAMP_CLI_PATH) through the shell as a user would, keeping
// stdout and stderr apart, so a test can check the exit code and every line of stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace edgestamp::test {

struct CliRun {
  int exit_code = -1;  // -1: killed by a signal (a crash)
  std::string out;
  std::string err;
};

inline std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// `arguments` is shell text: quote paths with shell_quoted().
inline CliRun run_cli(const std::string& cli, const std::string& arguments) {
  std::string pattern = std::filesystem::temp_directory_path() / "edgestamp_cli_XXXXXX";
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    ADD_FAILURE() << "mkstemp failed";
    return {};
  }
  ::close(fd);
  const std::string command = shell_quoted(cli) + " " + arguments + " 2>" + shell_quoted(pattern);
  CliRun run;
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
  std::ifstream in(pattern);
  std::ostringstream text;
  text << in.rdbuf();
  run.err = text.str();
  std::filesystem::remove(pattern);
  return run;
}

}  // namespace edgestamp::test
