// The DDS tests' common set-up: a domain id no other test holds, and the configuration they
// run (one demo-like axis: a 100-line encoder on a 1 Hz sine, naive and time stamping), with
// what each test varies as parameters.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace edgestamp::test {

// A DDS domain id in 1..232 (Fast DDS's own tests stay <= 232, so that every port derived
// from it is valid) that no other process on this machine holds, nor an earlier call of this
// one: ctest --parallel runs test processes side by side, from other build folders too, and
// two of them on one domain would see each other's samples and shared-memory ports.
//
// Each id is claimed by an exclusive flock on /tmp/edgestamp_test_domain_<id>.lock, held
// until the process exits (the kernel releases it then, however the process ends), so a
// claim cannot outlive its owner. The search starts at an offset from the pid, so parallel
// processes rarely try the same ids. 42 is left out: the examples' domain, a developer's.
inline int unique_domain_id() {
  constexpr int kFirst = 1, kCount = 232, kExamples = 42;
  static std::mutex mutex;
  static int next = static_cast<int>(::getpid() % kCount);
  const std::lock_guard<std::mutex> lock(mutex);
  for (int tried = 0; tried < kCount; ++tried) {
    const int id = kFirst + next++ % kCount;
    if (id == kExamples) continue;
    const std::string file = (std::filesystem::temp_directory_path() /
                              ("edgestamp_test_domain_" + std::to_string(id) + ".lock"))
                                 .string();
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;                                // another user's file: theirs
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return id;  // fd stays open: the claim
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id in 1..232: every one is claimed");
}

// What a DDS test varies; the defaults are those most of them run.
struct DdsTestConfig {
  int domain_id = -1;                // required: unique_domain_id()
  std::string transport = "shm";     // dds.transport
  double duration_s = 3600;          // card.duration_s
  std::optional<unsigned> seed = 5;  // card.errors.seed; none: an ideal encoder
  std::string axes;                  // the `axes:` value ("2", "[{id: 0}, {id: 5}]"); "": one
  std::vector<std::string> estimators{"naive", "ts0", "ts3"};  // of naive, ts0, ts3
  std::string samples;                                         // dds.samples; "": per_axis
  int depth = 0;  // dds.events and dds.estimates depth; 0: the default
  std::optional<double> stale_after_periods;
  std::string topic_prefix;  // dds.topic_prefix; "": the default
  // The keys of the card section, indented two spaces, instead of the simulated card's.
  std::string card;
  // More keys of the dds section, each line indented two spaces ("  profile: low_latency\n").
  std::string dds_extra;
};

// The configuration as YAML, for ConfigNode::from_string or a file for the CLI.
inline std::string dds_test_yaml(const DdsTestConfig& c) {
  if (c.domain_id < 0) ADD_FAILURE() << "DdsTestConfig::domain_id not set: unique_domain_id()";
  std::ostringstream y;
  if (!c.card.empty()) {
    y << "card:\n" << c.card;
  } else {
    y << "card:\n  lines: 100\n  duration_s: " << c.duration_s << "\n";
    if (c.seed) y << "  errors: {seed: " << *c.seed << "}\n";
    y << "  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}\n";
  }
  if (!c.axes.empty()) y << "axes: " << c.axes << "\n";
  y << "estimators:\n";
  for (const std::string& name : c.estimators) {
    if (name == "naive") {
      y << "  - {name: naive, type: naive_difference}\n";
    } else if (name == "ts0" || name == "ts3") {
      y << "  - {name: " << name
        << ", type: time_stamping, events: 5, order: 2, skip: " << name.back() << "}\n";
    } else {
      ADD_FAILURE() << "dds_test_yaml: no estimator '" << name << "' (naive, ts0, ts3)";
    }
  }
  y << "dds:\n  domain_id: " << c.domain_id << "\n  transport: " << c.transport << "\n";
  if (!c.topic_prefix.empty()) y << "  topic_prefix: " << c.topic_prefix << "\n";
  if (!c.samples.empty()) y << "  samples: " << c.samples << "\n";
  if (c.stale_after_periods) y << "  stale_after_periods: " << *c.stale_after_periods << "\n";
  if (c.depth > 0) {
    y << "  events: {depth: " << c.depth << "}\n  estimates: {depth: " << c.depth << "}\n";
  }
  y << c.dds_extra;
  return y.str();
}

}  // namespace edgestamp::test
