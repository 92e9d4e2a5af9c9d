// Options several subcommands share, each spelled, checked and explained in one place.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "edgestamp/config/dds_settings.hpp"

namespace edgestamp {

// The transports a command line may choose: all but xml, which needs an XML profile
// (dds.profiles_file) and so is chosen in a configuration only.
inline std::vector<std::string> command_line_transports() {
  return transport_names({Transport::kSharedMemory, Transport::kUdp, Transport::kIntraprocess});
}

// The check of every numeric option, on its text before CLI11 converts it: a finite number
// in [min, max] (or (min, max] when `above_min`), a whole one when `integer`. CLI11's own
// Range and PositiveNumber let "nan" through (every comparison with NaN is false), and
// PositiveNumber "inf"; its unsigned conversion takes "-1" as 2^64 - 1. A refusal is CLI11's
// ValidationError, "--seconds: '-1': must be ...", which main turns into one error line, exit 2.
inline CLI::Validator number_check(double min, double max, bool above_min, bool integer) {
  std::ostringstream range;
  range << std::setprecision(16) << (integer ? "a whole number" : "a finite number") << " in "
        << (above_min ? '(' : '[') << min << ", " << max << ']';
  const std::string wanted = range.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* first = text.c_str();
        const char* last = first + text.size();
        if (first != last && *first == '+') ++first;  // from_chars takes no sign but '-'
        double value = std::numeric_limits<double>::quiet_NaN();
        std::from_chars_result parsed{};
        if (integer) {
          long long whole = 0;
          parsed = std::from_chars(first, last, whole);
          value = static_cast<double>(whole);
        } else {
          parsed = std::from_chars(first, last, value);
        }
        const bool in_range = parsed.ec == std::errc{} && parsed.ptr == last && first != last &&
                              std::isfinite(value) && (above_min ? value > min : value >= min) &&
                              value <= max;
        return in_range ? std::string() : "'" + text + "': must be " + wanted;
      },
      wanted);
}

// Seconds a command runs or waits: > 0, and small enough that seconds x any rate is a count of
// periods and now + seconds a time point (1e9 s, 31 years).
inline constexpr double kMaxSeconds = 1e9;
inline CLI::Validator positive_seconds() { return number_check(0.0, kMaxSeconds, true, false); }
inline CLI::Validator whole_number(double min, double max) {
  return number_check(min, max, false, true);
}
// A DDS domain id Fast DDS accepts with every derived port valid (its tests use <= 232).
inline CLI::Validator domain_id_check() { return whole_number(0, 232); }

// --cpu N for `threads` ("the whole process", "the card's publishing thread", ...).
inline CLI::Option* add_cpu_option(CLI::App& command, int& cpu, const std::string& threads) {
  return command.add_option("--cpu", cpu, "Pin " + threads + " to this core (default: not pinned)")
      ->check(whole_number(0, 4095));
}

// --fifo PRIO for `threads`; 0 (the default) keeps the default scheduler.
inline CLI::Option* add_fifo_option(CLI::App& command, int& priority, const std::string& threads) {
  return command
      .add_option("--fifo", priority,
                  "Run " + threads +
                      " SCHED_FIFO at this priority, memory locked (default: not; needs root or "
                      "CAP_SYS_NICE)")
      ->check(whole_number(1, 99));
}

// --set KEY.PATH=VALUE (repeatable) of a command that reads a configuration: applied to its
// YAML before it is read (ConfigNode::load_file; config_overrides.cpp gives the syntax).
inline CLI::Option* add_set_option(CLI::App& command, std::vector<std::string>& overrides) {
  return command
      .add_option("--set", overrides,
                  "Override a config key: KEY.PATH=VALUE, e.g. card.errors.seed=3, "
                  "estimators.ts.skip=2 or estimators[1].skip=2 (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
}

// Both, for the same threads.
inline void add_real_time_options(CLI::App& command, int& cpu, int& priority,
                                  const std::string& threads) {
  add_cpu_option(command, cpu, threads);
  add_fifo_option(command, priority, threads);
}

}  // namespace edgestamp
