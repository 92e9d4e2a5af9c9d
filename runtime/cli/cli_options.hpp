// Options several subcommands share, each spelled, checked and explained in one place.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "edgestamp/config/dds_settings.hpp"

namespace edgestamp {

// The transports a command line may choose: all but xml, which needs an XML profile
// (dds.profiles_file) and so is chosen in a configuration only.
inline std::vector<std::string> command_line_transports() {
  return transport_names({Transport::kSharedMemory, Transport::kUdp, Transport::kIntraprocess});
}

// --cpu N for `threads` ("the whole process", "the card's publishing thread", ...).
inline CLI::Option* add_cpu_option(CLI::App& command, int& cpu, const std::string& threads) {
  return command.add_option("--cpu", cpu, "Pin " + threads + " to this core (default: not pinned)")
      ->check(CLI::NonNegativeNumber);
}

// --fifo PRIO for `threads`; 0 (the default) keeps the default scheduler.
inline CLI::Option* add_fifo_option(CLI::App& command, int& priority, const std::string& threads) {
  return command
      .add_option("--fifo", priority,
                  "Run " + threads +
                      " SCHED_FIFO at this priority, memory locked (default: not; needs root or "
                      "CAP_SYS_NICE)")
      ->check(CLI::Range(1, 99));
}

// Both, for the same threads.
inline void add_real_time_options(CLI::App& command, int& cpu, int& priority,
                                  const std::string& threads) {
  add_cpu_option(command, cpu, threads);
  add_fifo_option(command, priority, threads);
}

}  // namespace edgestamp
