// Process-wide scheduling for the measuring subcommands (`latency`, `scale`): applied before
// any participant exists, so the threads Fast DDS creates later inherit it.
#pragma once

namespace edgestamp {

// --cpu N: every thread of the process on one core. Throws edgestamp::Error when refused.
void pin_process(int cpu);

// --fifo P: every thread SCHED_FIFO at priority P, memory locked (no page fault lands in a
// period), as a control stack runs its real-time threads. Throws edgestamp::Error when refused.
void make_real_time(int priority);

}  // namespace edgestamp
