#include "stop_signal.hpp"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>

#include "edgestamp/dds/dds_context.hpp"

namespace edgestamp {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }  // async-signal-safe: a store

// Sleeps on the monotonic clock, through signals (they wake nanosleep early).
void sleep_for_s(double seconds) {
  timespec left{};
  left.tv_sec = static_cast<time_t>(std::floor(seconds));
  left.tv_nsec = static_cast<long>((seconds - std::floor(seconds)) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &left, &left) != 0) {
  }
}

}  // namespace

const std::atomic<bool>& stop_requested() {
  static const bool installed = [] {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    // A closed terminal or a supervisor's reload: the same clean stop, never the default
    // action (killed on the spot, shared memory left behind).
    sigaction(SIGHUP, &action, nullptr);
    return true;
  }();
  (void)installed;
  return g_stop;
}

void wait_for_stop(double seconds) {
  const auto& stop = stop_requested();
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop.load() && (seconds <= 0.0 || std::chrono::steady_clock::now() < until)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

namespace {

// The thread that tears down (main), held still while the watchdog cleans up: otherwise it
// could finish exit() half-way through the clean-up, or open and lock the files it checks.
pthread_t g_teardown_thread;
std::atomic<bool> g_teardown_held{false};
int hold_signal() { return SIGRTMIN + 5; }
extern "C" void on_hold_signal(int) {
  g_teardown_held.store(true);
  for (;;) ::pause();  // until the watchdog's _exit
}

// Writes a message without stdio: the held thread may hold stderr's lock.
void say(const char* text) {
  for (std::size_t left = std::strlen(text); left > 0;) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

void on_deadline(const char* message, int exit_status) {
  std::fflush(stdout);  // before the hold: the teardown thread never keeps stdio locked long
  std::fflush(stderr);
  ::pthread_kill(g_teardown_thread, hold_signal());
  for (int i = 0; i < 200 && !g_teardown_held.load(); ++i) sleep_for_s(0.001);
  say(message);
  char text[160];
  // Fast DDS would have removed these itself; left, they would look like a killed node's.
  const OwnShmFiles removed = remove_own_shm_files();
  if (removed.kept > 0) {
    std::snprintf(text, sizeof text,
                  "edgestamp: warning: %zu shared-memory port queues of this process kept: "
                  "another process still uses them\n",
                  removed.kept);
    say(text);
  }
  ::_exit(exit_status);
}

}  // namespace

namespace {

// The deadline's two watchdogs for `thread`: the one that holds it and cleans up after
// `seconds`, and the one that ends the process 2 s later if the clean-up blocks.
void start_deadline(pthread_t thread, double seconds, int exit_status, const std::string& message) {
  static std::atomic<bool> started{false};
  if (started.exchange(true)) return;
  g_teardown_thread = thread;
  struct sigaction action {};
  action.sa_handler = on_hold_signal;
  sigemptyset(&action.sa_mask);
  sigaction(hold_signal(), &action, nullptr);
  // Detached: nothing waits for them, and they touch no object that exit() destroys, so they
  // may still be asleep when the process exits normally, which is the usual end.
  std::thread([seconds, exit_status, message] {
    sleep_for_s(seconds);
    on_deadline(message.c_str(), exit_status);
  }).detach();
  // The clean-up allocates, and the held thread may hold a malloc lock: should that ever
  // block it, this one ends the process 2 s later, without the clean-up but still bounded.
  std::thread([seconds, exit_status] {
    sleep_for_s(seconds + 2.0);
    say("edgestamp: warning: shared-memory clean-up blocked; exiting without it\n");
    ::_exit(exit_status);
  }).detach();
}

}  // namespace

void start_teardown_deadline(double seconds, int exit_status) {
  char text[160];
  std::snprintf(text, sizeof text,
                "edgestamp: warning: Fast DDS teardown took longer than %g s; exiting without "
                "it\n",
                seconds);
  start_deadline(::pthread_self(), seconds, exit_status, text);
}

StopDeadline::StopDeadline(double seconds)
    : watcher_([this, seconds, thread = ::pthread_self()] {
        const auto& stop = stop_requested();
        while (!stop.load() && !done_.load()) sleep_for_s(0.01);
        if (done_.load()) return;
        char text[200];
        std::snprintf(text, sizeof text,
                      "edgestamp: error: the card did not return within %g s of the stop (a "
                      "card driver's read() that does not return); exiting without teardown\n",
                      seconds);
        // Exit 1: a runtime failure of the driver, not of the configuration.
        const std::string message = text;
        for (double waited = 0; waited < seconds && !done_.load(); waited += 0.01) {
          sleep_for_s(0.01);
        }
        if (!done_.load()) start_deadline(thread, 0.0, 1, message);
      }) {}

StopDeadline::~StopDeadline() {
  done_.store(true);
  watcher_.join();
}

TeardownDeadline::~TeardownDeadline() {
  start_teardown_deadline(seconds_, std::uncaught_exceptions() > 0 ? 2 : 0);
}

}  // namespace edgestamp
