// A node of the CLI run as a child process with stdout and stderr in files, for tests that
// kill and restart nodes. The destructor kills and reaps a child still running, so a failed
// assertion never leaves a node publishing into the next test's domain.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "file_text.hpp"

extern char** environ;

namespace edgestamp::test {

class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& args, const std::string& out_path,
               const std::string& err_path)
      : err_path_(err_path) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool started() const { return pid_ > 0; }
  // Not yet exited (and not yet reaped).
  bool running() {
    if (pid_ <= 0 || exit_code_ >= 0) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == 0) return true;
    exit_code_ = r == pid_ ? decode(status) : 255;
    return false;
  }
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  // The exit code, or 128 + the signal that ended it; blocks until it exits.
  int wait() {
    if (pid_ <= 0) return -1;
    if (exit_code_ >= 0) return exit_code_;
    int status = 0;
    exit_code_ = ::waitpid(pid_, &status, 0) == pid_ ? decode(status) : 255;
    return exit_code_;
  }
  std::string err() const { return file_text(err_path_); }

 private:
  static int decode(int status) {
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  pid_t pid_ = -1;
  int exit_code_ = -1;
  std::string err_path_;
};

}  // namespace edgestamp::test
