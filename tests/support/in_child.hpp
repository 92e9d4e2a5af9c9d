// Runs part of a test in a forked child: for what must not touch the test process (resource
// limits, a mount namespace of its own) or might block (a FIFO opened for reading). The child
// reports one string through a pipe; gtest assertions belong in the parent.
#pragma once

#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <thread>

namespace edgestamp::test {

struct ChildResult {
  bool finished = false;  // false: still running after the timeout, killed
  std::string report;     // what `body` returned
};

// `body` runs in the child; what it returns (or "exception: ..." when it throws) is the report.
inline ChildResult run_in_child(const std::function<std::string()>& body,
                                std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  ChildResult result;
  int fds[2];
  if (::pipe(fds) != 0) return {false, "pipe failed"};
  const pid_t child = ::fork();
  if (child < 0) return {false, "fork failed"};
  if (child == 0) {
    ::close(fds[0]);
    std::string report;
    try {
      report = body();
    } catch (const std::exception& e) {
      report = std::string("exception: ") + e.what();
    }
    const char* data = report.data();
    std::size_t left = report.size();
    while (left > 0) {
      const ssize_t n = ::write(fds[1], data, left);
      if (n <= 0) break;
      data += n;
      left -= static_cast<std::size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (::waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      ::close(fds[0]);
      return result;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  result.finished = WIFEXITED(status);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0) {
    result.report.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  return result;
}

// In a child: a mount namespace of its own, so that what it mounts disappears with it (even
// when the test fails half-way). Empty on success, else why not (not root, no CAP_SYS_ADMIN).
inline std::string private_mount_namespace() {
  if (::unshare(CLONE_NEWNS) != 0)
    return std::string("unshare(CLONE_NEWNS): ") + std::strerror(errno);
  if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
    return std::string("mount --make-rprivate /: ") + std::strerror(errno);
  }
  return {};
}

// A tmpfs of `size` (mount's size= text) on `dir`, in the child's own namespace.
inline std::string mount_tmpfs(const std::string& dir, const std::string& size) {
  const std::string options = "size=" + size;
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) != 0) {
    return std::string("mount -t tmpfs: ") + std::strerror(errno);
  }
  return {};
}

inline std::string remount_read_only(const std::string& dir) {
  if (::mount(nullptr, dir.c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr) != 0) {
    return std::string("mount -o remount,ro: ") + std::strerror(errno);
  }
  return {};
}

}  // namespace edgestamp::test
