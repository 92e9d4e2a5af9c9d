// `edgestamp record` (issue 15): a live card recorded, then replayed by `compare`, must give
// the host's live estimates bit for bit; a gap in the live stream must be in the recording's
// report. Real processes (card, host, recorder) and an in-test subscriber of the estimates.
// Part of the serial test_node_processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/dds/recorder.hpp"
#include "expect_error.hpp"
#include "polling.hpp"
#include "recording_replay.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::replay;
using test::slurp;
using test::wait_until;

using Clock = std::chrono::steady_clock;

// Two axes on different motions, the three kinds of estimator the issue names.
std::string live_yaml(int domain, const std::string& samples, const std::string& prefix,
                      int depth = 1000, const std::string& naming = "native") {
  std::ostringstream y;
  y << "card:\n  lines: 100\n  duration_s: 3600\n  errors: {seed: 5}\n"
       "  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}\n"
       "axes:\n  - {id: 0}\n"
       // Axis 3 crosses up to 1.3 edges a period and its FIFO holds one: it overflows.
       "  - {id: 3, card: {fifo_depth: 1, profile: {type: sine, amplitude_rad: pi, "
       "frequency_hz: 2}}}\n"
       "estimators:\n"
       "  - {name: naive, type: naive_difference}\n"
       "  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 3}\n"
       "  - {name: pll, type: pll, bandwidth_hz: 20, order: 3}\n"
       "dds:\n  domain_id: "
    << domain << "\n  transport: shm\n  samples: " << samples << "\n  topic_prefix: " << prefix
    << "\n  events: {depth: " << depth << "}\n  estimates: {depth: " << depth << "}\n"
    << "  naming: " << naming << "\n";
  return y.str();
}

struct Live {
  double position, velocity, acceleration;
  std::uint32_t status;
};
using Key = std::tuple<std::uint32_t, std::string, std::uint64_t>;  // axis, estimator, sequence

// Every fresh estimate the host publishes (STALE republications of a silent card aside).
class LiveEstimates {
 public:
  explicit LiveEstimates(const RuntimeConfig& config)
      : dds_(config.dds, "test_record_subscriber", config.rate_hz),
        monitor_(dds_, false, [this](const msg::Estimate& e) {
          if ((e.status() & status::kStale) != 0) return;
          const std::lock_guard<std::mutex> lock(mutex_);
          live_[{e.axis(), e.estimator().data(), e.source_sequence_number()}] = {
              e.position(), e.velocity(), e.acceleration(), e.status()};
        }) {}
  bool wait_for_host(double timeout_s) { return monitor_.wait_for_writers(1, timeout_s); }
  std::size_t size() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return live_.size();
  }
  std::map<Key, Live> take() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return live_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<Key, Live> live_;
  DdsContext dds_;
  EstimateMonitor monitor_;
};

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Compares the replay of `run` (axis `axis`, from live sequence `first`) with the live
// estimates; returns how many samples matched bit for bit, per estimator, and counts each
// mismatch as a failure (the first few reported).
std::map<std::string, std::size_t> expect_bit_for_bit(
    const ScenarioRun& run, std::uint32_t axis, std::uint64_t first,
    const std::map<Key, Live>& live, std::size_t limit = std::numeric_limits<std::size_t>::max()) {
  std::map<std::string, std::size_t> matched;
  for (const EstimatorRun& e : run.estimators) {
    std::size_t reported = 0;
    for (std::size_t k = 0; k < std::min(e.estimates.size(), limit); ++k) {
      const auto it = live.find({axis, e.name, first + k});
      if (it == live.end()) {
        if (++reported <= 3)
          ADD_FAILURE() << e.name << " axis " << axis << " seq " << first + k
                        << ": the host published no estimate";
        continue;
      }
      const Estimate& r = e.estimates[k];
      const Live& l = it->second;
      // The plugin's EVENTS_LOST too: the card's FIFO overflow is replayed, not only counted.
      const bool lost_alike =
          ((r.status ^ l.status) & std::uint32_t{EDGESTAMP_STATUS_EVENTS_LOST}) == 0;
      if (same_bits(r.position, l.position) && same_bits(r.velocity, l.velocity) &&
          same_bits(r.acceleration, l.acceleration) && lost_alike) {
        ++matched[e.name];
      } else if (++reported <= 3) {
        ADD_FAILURE() << e.name << " axis " << axis << " seq " << first + k << ": replay "
                      << r.position << " " << r.velocity << " " << r.acceleration << ", live "
                      << l.position << " " << l.velocity << " " << l.acceleration
                      << (lost_alike ? "" : ", EVENTS_LOST differs");
      }
    }
  }
  return matched;
}

struct Nodes {
  std::string cli = EDGESTAMP_CLI_PATH;
  test::TempDir dir;
  std::string config_path;
  RuntimeConfig config;
  std::string recording;
  std::string path(const char* name) const { return (dir.path() / name).string(); }
};

TEST(Record, ALiveRunRecordedAndComparedReproducesTheHostsEstimatesBitForBit) {
  Nodes n;
  const std::string yaml =
      live_yaml(test::unique_domain_id(), "per_period", "rec" + std::to_string(::getpid()) + "/");
  n.config_path = n.dir.write("live.yaml", yaml);
  n.config = load_runtime_config(ConfigNode::from_string(yaml, "live.yaml"));
  n.recording = n.path("recording");
  LiveEstimates live(n.config);

  test::ChildProcess host({n.cli, "host", n.config_path, "--seconds", "40"}, n.path("host.out"),
                          n.path("host.err"));
  test::ChildProcess recorder({n.cli, "record", n.config_path, "--out", n.recording},
                              n.path("record.out"), n.path("record.err"));
  ASSERT_TRUE(host.started() && recorder.started());
  ASSERT_TRUE(live.wait_for_host(20.0)) << host.err();
  // The card starts once both the host and the recorder read its events: both see sample 0.
  test::ChildProcess card(
      {n.cli, "card", n.config_path, "--seconds", "5", "--wait-for-readers", "2"},
      n.path("card.out"), n.path("card.err"));
  ASSERT_TRUE(card.started());
  EXPECT_EQ(card.wait(), 0) << card.err();
  ASSERT_TRUE(wait_until(5.0, [&] { return live.size() >= 2 * 3 * 5000; })) << host.err();
  recorder.signal(SIGINT);
  EXPECT_EQ(recorder.wait(), 0) << recorder.err();
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();

  const std::string report = slurp(n.path("record.out"));
  EXPECT_NE(report.find("record: axis 0: 5000 samples (sequences 0 to 4999)"), std::string::npos)
      << report << recorder.err();
  EXPECT_NE(report.find("record: axis 3: 5000 samples (sequences 0 to 4999)"), std::string::npos)
      << report;
  const std::string metadata = slurp(n.recording + "/recording.yaml");
  EXPECT_NE(metadata.find("complete: true"), std::string::npos) << metadata;
  EXPECT_NE(metadata.find("layout: per_period"), std::string::npos) << metadata;
  // Axis 3's overflow, counted and replayed (its stand-in rows dropped again by the replay).
  const YAML::Node axis3 = YAML::LoadFile(n.recording + "/recording.yaml")["axes"][1];
  EXPECT_GT(axis3["events_lost"].as<std::uint64_t>(), 100u);
  EXPECT_EQ(axis3["overflow_not_replayed"].as<std::uint64_t>(), 0u);
  EXPECT_NE(recorder.err().find("axis 3: the card's FIFO dropped"), std::string::npos)
      << recorder.err();
  EXPECT_TRUE(std::filesystem::exists(n.recording + "/axis0/truth.csv"));
  EXPECT_TRUE(std::filesystem::exists(n.recording + "/axis3/truth.csv"));

  const std::map<Key, Live> estimates = live.take();
  const auto runs = replay(n.recording + "/replay.yaml");
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& [name, axis] :
       {std::pair<std::string, std::uint32_t>{"axis0", 0}, {"axis3", 3}}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(runs.count(name), 1u);
    const ScenarioRun& run = runs.at(name);
    EXPECT_TRUE(run.has_reference) << "the truth topic was recorded";
    const auto matched = expect_bit_for_bit(run, axis, 0, estimates);
    for (const char* estimator : {"naive", "ts", "pll"}) {
      EXPECT_EQ(matched.count(estimator) ? matched.at(estimator) : 0u, 5000u) << estimator;
    }
    if (axis == 3) {
      std::size_t lost = 0;
      for (const Estimate& e : run.estimators[1].estimates) {
        lost += (e.status & EDGESTAMP_STATUS_EVENTS_LOST) != 0 ? 1 : 0;
      }
      EXPECT_GT(lost, 100u) << "the replay flags the samples whose events the card lost";
    }
  }

  // The CLI accepts the recording from any working directory (its paths are absolute).
  const test::CliRun compare = test::run_cli(
      "/bin/sh",
      "-c " + test::shell_quoted("cd / && " + test::shell_quoted(n.cli) + " compare " +
                                 test::shell_quoted(n.recording + "/replay.yaml") +
                                 " --no-plots --out " + test::shell_quoted(n.path("compared"))));
  EXPECT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_NE(compare.out.find("axis3"), std::string::npos) << compare.out;
}

// dds.naming: ros2 (rt/ topics, edgestamp_msgs types, keyless): the recorder subscribes by
// the same names as the card publishes, both layouts, and misses nothing.
TEST(Record, InRos2NamingItRecordsEverySampleTheCardPublishes) {
  for (const std::string samples : {"per_axis", "per_period"}) {
    SCOPED_TRACE(samples);
    Nodes n;
    const std::string yaml =
        live_yaml(test::unique_domain_id(), samples, "rec" + std::to_string(::getpid()) + "/",
                  // keyless: the depth is per topic (docs/ros2.md), so
                  // every batch of both axes' 2 s at 1 kHz
                  2 * 2000, "ros2");
    n.config_path = n.dir.write("live.yaml", yaml);
    n.recording = n.path("recording");
    test::ChildProcess recorder({n.cli, "record", n.config_path, "--out", n.recording},
                                n.path("record.out"), n.path("record.err"));
    ASSERT_TRUE(recorder.started());
    test::ChildProcess card(
        {n.cli, "card", n.config_path, "--seconds", "2", "--wait-for-readers", "1"},
        n.path("card.out"), n.path("card.err"));
    ASSERT_TRUE(card.started());
    EXPECT_EQ(card.wait(), 0) << card.err();
    // Both axes' 2000 samples flushed (every 0.5 s) before the stop.
    const auto flushed = [&] {
      const std::string text = slurp(n.recording + "/recording.yaml");
      std::size_t count = 0;
      for (std::size_t at = text.find("samples: 2000"); at != std::string::npos;
           at = text.find("samples: 2000", at + 1)) {
        ++count;
      }
      return count >= 2;
    };
    EXPECT_TRUE(wait_until(10.0, flushed)) << recorder.err();
    recorder.signal(SIGINT);
    EXPECT_EQ(recorder.wait(), 0) << recorder.err();
    const std::string report = slurp(n.path("record.out"));
    for (const char* axis : {"axis 0", "axis 3"}) {
      EXPECT_NE(
          report.find(std::string("record: ") + axis + ": 2000 samples (sequences 0 to 1999)"),
          std::string::npos)
          << report << recorder.err();
    }
    EXPECT_NE(slurp(n.recording + "/recording.yaml").find("complete: true"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(n.recording + "/axis3/truth.csv"));
  }
}

TEST(Record, AGapInTheLiveStreamIsReportedAndTheReplayRestartsAfterIt) {
  Nodes n;
  const std::string yaml =
      // A history of 100 periods: the card publishes at most that much of what it slept
      // through, and skips the rest.
      live_yaml(test::unique_domain_id(), "per_axis", "recgap" + std::to_string(::getpid()) + "/",
                100);
  n.config_path = n.dir.write("live.yaml", yaml);
  n.config = load_runtime_config(ConfigNode::from_string(yaml, "live.yaml"));
  n.recording = n.path("recording");
  LiveEstimates live(n.config);

  test::ChildProcess host({n.cli, "host", n.config_path, "--seconds", "40"}, n.path("host.out"),
                          n.path("host.err"));
  test::ChildProcess recorder(
      {n.cli, "record", n.config_path, "--out", n.recording, "--seconds", "30"},
      n.path("record.out"), n.path("record.err"));
  ASSERT_TRUE(host.started() && recorder.started());
  ASSERT_TRUE(live.wait_for_host(20.0)) << host.err();
  test::ChildProcess card(
      {n.cli, "card", n.config_path, "--seconds", "3", "--wait-for-readers", "2"},
      n.path("card.out"), n.path("card.err"));
  ASSERT_TRUE(card.started());
  ASSERT_TRUE(wait_until(20.0, [&] { return live.size() >= 2 * 3 * 500; })) << card.err();
  // A stopped card skips what it slept through (docs/reliability.md, "Timeliness"): far more
  // periods than its events history (1000 here) are missing from the stream.
  card.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  card.signal(SIGCONT);
  EXPECT_EQ(card.wait(), 0) << card.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  recorder.signal(SIGTERM);
  EXPECT_EQ(recorder.wait(), 0) << recorder.err();
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();

  // In the report on stdout, for each axis, and in the metadata with the missing sequences.
  const std::string report = slurp(n.path("record.out"));
  for (const char* axis : {"record: axis 0: ", "record: axis 3: "}) {
    const std::size_t at = report.find(axis);
    ASSERT_NE(at, std::string::npos) << report << recorder.err();
    const std::string line = report.substr(at, report.find('\n', at) - at);
    EXPECT_NE(line.find("gap"), std::string::npos) << line;
    EXPECT_NE(line.find("missing (first gap: sequences "), std::string::npos) << line;
    EXPECT_EQ(line.find("no gaps"), std::string::npos) << line;
  }
  const YAML::Node metadata = YAML::LoadFile(n.recording + "/recording.yaml");
  ASSERT_TRUE(metadata["axes"].IsSequence());
  ASSERT_EQ(metadata["axes"].size(), 2u);
  for (const YAML::Node& axis : metadata["axes"]) {
    SCOPED_TRACE(axis["id"].as<std::string>());
    EXPECT_GE(axis["gaps"].as<std::uint64_t>(), 1u);
    EXPECT_GE(axis["missing"].as<std::uint64_t>(), 500u) << "1.3 s stopped at 1 kHz";
    const YAML::Node gap = axis["gap_list"][0];
    ASSERT_TRUE(gap.IsMap());
    EXPECT_GT(gap["first"].as<std::uint64_t>(), 400u);
    EXPECT_GE(gap["last"].as<std::uint64_t>(), gap["first"].as<std::uint64_t>());
    const YAML::Node segments = axis["segments"];
    ASSERT_GE(segments.size(), 2u) << "the replay restarts after the gap";
    EXPECT_EQ(segments[1]["first_sequence"].as<std::uint64_t>(),
              gap["last"].as<std::uint64_t>() + 1);
    EXPECT_EQ(axis["batches"].as<std::uint64_t>() + axis["missing"].as<std::uint64_t>(),
              axis["last_sequence"].as<std::uint64_t>() + 1)
        << "every sequence number recorded or counted missing";
  }

  // Up to the gap, the replay is the host's estimates bit for bit (per_axis batches). Around
  // the stall the host itself may drop the batch before the gap: repaired after newer ones,
  // it is out of order for the host, not for the recorder. The comparison ends there too.
  const std::map<Key, Live> estimates = live.take();
  const auto runs = replay(n.recording + "/replay.yaml");
  for (const auto& [name, axis] :
       {std::pair<std::string, std::uint32_t>{"axis0", 0}, {"axis3", 3}}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(runs.count(name), 1u);
    std::uint64_t compared =
        metadata["axes"][axis == 0 ? 0 : 1]["gap_list"][0]["first"].as<std::uint64_t>();
    for (const char* estimator : {"naive", "ts", "pll"}) {
      std::uint64_t published = 0;
      while (estimates.count({axis, estimator, published}) != 0) ++published;
      compared = std::min(compared, published);
    }
    // The card was stopped after 500 samples; a sanitizer-slowed host may drop one well before
    // (149 in one ASan run), which ends the bit-for-bit prefix there.
    EXPECT_GT(compared, 100u) << "the card was stopped after 500 samples";
    const auto matched = expect_bit_for_bit(runs.at(name), axis, 0, estimates, compared);
    for (const char* estimator : {"naive", "ts", "pll"}) {
      EXPECT_EQ(matched.count(estimator) ? matched.at(estimator) : 0u, compared) << estimator;
    }
  }
}

TEST(Record, AnOutThatIsNotANewOrEmptyDirectoryOrBadAxesAreRefusedWithOneLine) {
  const test::TempDir dir;
  const std::string config =
      dir.write("live.yaml", live_yaml(test::unique_domain_id(), "per_axis", "refused/"));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const std::string full = (dir.path() / "full").string();
  std::filesystem::create_directory(full);
  dir.write("full/something", "x");
  const auto run = [&](const std::string& arguments) {
    return test::run_cli(cli, "record " + test::shell_quoted(config) + " " + arguments);
  };
  struct Case {
    std::string arguments, expected;
  };
  const std::vector<Case> cases = {
      {"--out " + test::shell_quoted(full), "exists and is not empty"},
      {"--out " + test::shell_quoted(config), "exists and is not a directory"},
      {"--out /proc/edgestamp_record_test", "cannot create the directory"},
      {"--out " + test::shell_quoted((dir.path() / "new").string()) + " --axes 0,x",
       "--axes '0,x': give axis ids"},
      {"--out " + test::shell_quoted((dir.path() / "new").string()) + " --seconds -1", "--seconds"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.arguments);
    const test::CliRun r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("edgestamp: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(full + "/something"), "x") << "an existing recording is never touched";
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "new")) << "refused before creating it";
}

}  // namespace
}  // namespace edgestamp
