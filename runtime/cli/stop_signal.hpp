// SIGINT, SIGTERM and SIGHUP ask a node to stop; it then prints its statistics, deletes its
// DDS entities and exits 0. The deletion is bounded (TeardownDeadline, docs/reliability.md
// "Shutdown"): Fast DDS's teardown cannot hold a stopped node for longer than the deadline.
#pragma once

#include <atomic>
#include <thread>

namespace edgestamp {

// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& stop_requested();

// Sleeps until a stop is requested or `seconds` have passed (seconds <= 0: forever).
void wait_for_stop(double seconds);

// How long a node's DDS teardown may take once its statistics are out.
inline constexpr double kTeardownDeadlineS = 5.0;

// Declare it after a node's DDS objects: its destructor, which runs just before theirs,
// starts the deadline. If the process has not exited `seconds` later (Fast DDS's destructors,
// or its singletons at exit, still busy), a watchdog thread flushes stdout and stderr, says
// `edgestamp: warning: Fast DDS teardown took longer than 5 s; exiting without it`, removes
// the shared-memory files of this process's own participants (remove_own_shm_files) and ends
// the process with the status it would have had: 0, or 2 when an error is unwinding.
class TeardownDeadline {
 public:
  explicit TeardownDeadline(double seconds = kTeardownDeadlineS) : seconds_(seconds) {}
  ~TeardownDeadline();
  TeardownDeadline(const TeardownDeadline&) = delete;
  TeardownDeadline& operator=(const TeardownDeadline&) = delete;

 private:
  double seconds_;
};

// Starts that watchdog now (TeardownDeadline's destructor does); later calls do nothing.
void start_teardown_deadline(double seconds, int exit_status);

// Bounds a card node's run itself once a stop is asked: a card driver whose read() blocks for
// ever would otherwise hold the node (docs/plugins.md). If the thread that built it has not
// destroyed it `seconds` after the stop request, the process says so (`edgestamp: error: the
// card did not return within S s of the stop ...`), removes its shared-memory files and exits
// 1, as TeardownDeadline does. Declare it around the card's run().
class StopDeadline {
 public:
  explicit StopDeadline(double seconds);
  ~StopDeadline();
  StopDeadline(const StopDeadline&) = delete;
  StopDeadline& operator=(const StopDeadline&) = delete;

 private:
  std::atomic<bool> done_{false};
  std::thread watcher_;
};

}  // namespace edgestamp
