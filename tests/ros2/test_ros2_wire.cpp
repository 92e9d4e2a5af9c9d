// dds.naming: ros2 against another DDS vendor (issue 16): a Cyclone DDS reader typed by the
// ROS 2 message (tests/ros2/cyclone_reader.c: edgestamp_msgs::msg::dds_::Estimate_ from
// ros2/edgestamp_msgs/msg/Estimate.idl, keyless) subscribes to rt/edgestamp/estimates over
// UDP, and what it reads is what compare computes for the same simulated card, bit for bit:
// the same values as the native mode (which equals compare: tests/dds/test_per_axis.cpp).
// A topic or type name, a key or a CDR layout that differed would match nothing, or deliver
// other numbers. Real processes: card, host and the reader. Built only with Cyclone DDS.
#include <gtest/gtest.h>
#include <signal.h>

#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::slurp;

struct Read {
  std::uint32_t status = 0;
  double position = 0, velocity = 0, acceleration = 0, sample_time_s = 0;
};
using Key = std::tuple<std::uint32_t, std::string, std::uint64_t>;  // axis, estimator, sequence

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

double hex_double(const std::string& text) { return std::strtod(text.c_str(), nullptr); }

// The reader's lines (cyclone_reader.c); STALE republications of the last estimates (the
// card's end, a deadline on a loaded machine) are not new samples.
std::map<Key, Read> parse_reader(const std::string& out, std::size_t& stale, std::size_t& dup) {
  std::map<Key, Read> read;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::uint32_t axis = 0;
    std::string name, p, v, a, t;
    std::uint64_t seq = 0;
    Read r;
    if (!(fields >> axis >> name >> seq >> r.status >> p >> v >> a >> t)) {
      ADD_FAILURE() << "cyclone_reader printed '" << line << "'";
      continue;
    }
    if ((r.status & status::kStale) != 0) {
      ++stale;
      continue;
    }
    r.position = hex_double(p);
    r.velocity = hex_double(v);
    r.acceleration = hex_double(a);
    r.sample_time_s = hex_double(t);
    if (!read.emplace(Key{axis, name, seq}, r).second) ++dup;
  }
  return read;
}

TEST(Ros2Wire, ACycloneDdsReaderOfTheRos2MessageGetsTheEstimatesBitForBit) {
  const test::TempDir dir;
  test::DdsTestConfig nodes;  // one axis, naive, ts0 and ts3
  nodes.domain_id = test::unique_domain_id();
  nodes.transport = "udp";
  nodes.duration_s = 2;  // 2000 periods at 1 kHz: compare replays the same card
  nodes.depth = 1000;    // a card or host slowed by a loaded machine still repairs every sample
  const std::string yaml = test::dds_test_yaml(nodes) + "  naming: ros2\n";
  const std::string config = dir.write("ros2.yaml", yaml);
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };
  constexpr std::size_t kSamples = 2000, kEstimators = 3;

  test::ChildProcess reader(
      {EDGESTAMP_CYCLONE_READER, std::to_string(nodes.domain_id), "rt/edgestamp/estimates",
       std::to_string(kSamples * kEstimators), "60"},
      path("reader.out"), path("reader.err"));
  test::ChildProcess host({cli, "host", config, "--seconds", "60"}, path("host.out"),
                          path("host.err"));
  ASSERT_TRUE(reader.started());
  ASSERT_TRUE(host.started());
  // The reader has matched the host's estimates writer: keyless with the ROS 2 type name on
  // the rt/ topic, or Cyclone would not match it. Then the card, once the host reads it.
  ASSERT_TRUE(test::wait_until(
      30.0,
      [&] { return slurp(path("reader.err")).find("matched 1 writers") != std::string::npos; }))
      << "the Cyclone reader matched no writer: " << slurp(path("reader.err"))
      << slurp(path("host.err"));
  test::ChildProcess card({cli, "card", config, "--wait-for-readers", "1"}, path("card.out"),
                          path("card.err"));
  ASSERT_TRUE(card.started());
  EXPECT_EQ(card.wait(), 0) << card.err();
  // The reader exits once it has every estimate; then the host is stopped as an operator does.
  ASSERT_TRUE(test::wait_until(20.0, [&] { return !reader.running(); }))
      << "the reader did not get " << kSamples * kEstimators << " samples: " << reader.err();
  EXPECT_EQ(reader.wait(), 0) << reader.err();
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();
  EXPECT_NE(slurp(path("card.err")).find("card: 2000 periods, 2000 batches"), std::string::npos)
      << slurp(path("card.err"));

  std::size_t stale = 0, duplicates = 0;
  const std::map<Key, Read> read = parse_reader(slurp(path("reader.out")), stale, duplicates);
  EXPECT_EQ(duplicates, 0u);

  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const CompareConfig compare = load_compare_config(ConfigNode::from_string(yaml, "ros2.yaml"));
  const ScenarioRun reference = run_scenario(compare.scenarios[0], compare, *plugin);
  ASSERT_EQ(reference.estimators.size(), kEstimators);
  std::size_t matched = 0, reported = 0;
  for (const EstimatorRun& run : reference.estimators) {
    ASSERT_EQ(run.estimates.size(), kSamples) << run.name;
    for (std::size_t k = 0; k < kSamples; ++k) {
      const auto it = read.find({0u, run.name, k});
      if (it == read.end()) {
        if (++reported <= 3) ADD_FAILURE() << run.name << " seq " << k << ": not received";
        continue;
      }
      const Estimate& e = run.estimates[k];
      const Read& r = it->second;
      // LATE is what timing alone may add (a loaded machine): VALID is cleared then.
      const bool late = (r.status & status::kLate) != 0;
      const std::uint32_t expected_status =
          late ? (e.status | status::kLate) & ~status::kValid : e.status;
      if (same_bits(r.position, e.position) && same_bits(r.velocity, e.velocity) &&
          same_bits(r.acceleration, e.acceleration) && r.status == expected_status &&
          same_bits(r.sample_time_s, static_cast<double>(k) / 1000.0)) {  // the host's
        ++matched;
      } else if (++reported <= 3) {
        ADD_FAILURE() << run.name << " seq " << k << ": Cyclone read " << r.position << " "
                      << r.velocity << " " << r.acceleration << " status " << r.status
                      << ", compare " << e.position << " " << e.velocity << " " << e.acceleration
                      << " status " << e.status;
      }
    }
  }
  EXPECT_EQ(matched, kSamples * kEstimators);
  std::printf("Cyclone DDS read %zu estimates, %zu bit for bit as compare, %zu STALE ignored\n",
              read.size(), matched, stale);
}

}  // namespace
}  // namespace edgestamp
