// The command line of the controller example: `--flag value` pairs, all optional.
#pragma once

#include <exception>
#include <string>

namespace controller {

struct Options {
  int domain = 42;  // examples/demo.yaml
  unsigned axis = 0;
  std::string estimator = "ts_skip3";
  double seconds = 0.0;
  std::string prefix = "edgestamp/";
  bool ros2 = false;        // --naming ros2: the host's dds.naming ros2 (docs/ros2.md)
  double rate_hz = 1000.0;  // the card's sample rate; only the deadline depends on it
  double max_rms = 5e-3;    // [rad]: a third of one encoder count (400 counts/rev)
};

inline constexpr const char* kUsage =
    "usage: controller [--domain N] [--axis N] [--estimator NAME] [--seconds S (0: until "
    "SIGINT)]\n                  [--prefix P] [--naming native|ros2] [--rate-hz HZ]\n"
    "                  [--max-rms RAD]\n";

// --flag value pairs; false on an unknown flag, a missing value or a number that is not one.
inline bool parse(int argc, char** argv, Options& o) try {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], v = argv[i + 1];
    // clang-format off
    if (flag == "--domain") o.domain = std::stoi(v);
    else if (flag == "--axis") o.axis = static_cast<unsigned>(std::stoul(v));
    else if (flag == "--estimator") o.estimator = v;
    else if (flag == "--seconds") o.seconds = std::stod(v);
    else if (flag == "--prefix") o.prefix = v;
    else if (flag == "--naming" && (v == "native" || v == "ros2")) o.ros2 = v == "ros2";
    else if (flag == "--rate-hz") o.rate_hz = std::stod(v);
    else if (flag == "--max-rms") o.max_rms = std::stod(v);
    else return false;
    // clang-format on
  }
  return argc % 2 == 1 && o.estimator.size() < 32 && o.rate_hz > 0.0;
} catch (const std::exception&) {
  return false;
}

}  // namespace controller
