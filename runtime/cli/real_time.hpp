// Scheduling for the subcommands that run real-time work (`latency`, `scale`, `card`, `host`,
// `run`): CPU affinity and SCHED_FIFO, with the errors a missing privilege gives.
#pragma once

namespace edgestamp {

// Which threads a setting reaches.
enum class Threads {
  // Every thread of the process. Applied before any participant exists, the threads Fast
  // DDS creates later (listeners, receive, events, discovery) inherit it too.
  kProcess,
  kCaller,  // only the calling thread (the card's publishing loop)
};

// --cpu N: the threads on one core. Throws edgestamp::Error when refused.
void pin_to_cpu(int cpu, Threads threads = Threads::kProcess);

// --fifo P: the threads SCHED_FIFO at priority P, memory locked (no page fault lands in a
// period), as a control stack runs its real-time threads. Throws edgestamp::Error when refused.
void make_real_time(int priority, Threads threads = Threads::kProcess);

}  // namespace edgestamp
