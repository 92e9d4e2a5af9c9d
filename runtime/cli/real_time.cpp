#include "real_time.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <filesystem>
#include <string>

#include "edgestamp/core/error.hpp"

namespace edgestamp {
namespace {

template <typename Apply>
void for_each_thread(Threads threads, Apply apply) {
  if (threads == Threads::kCaller) {
    apply(0);  // to sched_setaffinity and sched_setscheduler, 0 is the calling thread
    return;
  }
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    apply(static_cast<pid_t>(std::stol(task.path().filename().string())));
  }
}

}  // namespace

void pin_to_cpu(int cpu, Threads threads) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(static_cast<std::size_t>(cpu), &one);
  for_each_thread(threads, [&](pid_t tid) {
    if (sched_setaffinity(tid, sizeof one, &one) != 0) {
      throw Error("--cpu " + std::to_string(cpu) + ": sched_setaffinity refused that core");
    }
  });
}

void make_real_time(int priority, Threads threads) {
  sched_param param{};
  param.sched_priority = priority;
  for_each_thread(threads, [&](pid_t tid) {
    if (sched_setscheduler(tid, SCHED_FIFO, &param) != 0) {
      throw Error("--fifo " + std::to_string(priority) +
                  ": sched_setscheduler refused SCHED_FIFO (needs root or CAP_SYS_NICE)");
    }
  });
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    throw Error("--fifo: mlockall refused (raise the memlock limit)");
  }
}

}  // namespace edgestamp
