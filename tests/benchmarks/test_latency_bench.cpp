// `edgestamp latency` as a library. Benchmarks never gate on a time: these tests check that
// every sample arrives and that the statistics and the JSON are consistent, never how fast.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/benchmarks/demo_config.hpp"
#include "edgestamp/benchmarks/latency_bench.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "shm_segments.hpp"

namespace edgestamp {
namespace {

const LatencyStats* row(const LatencyReport& report, const std::string& path,
                        const std::string& transport) {
  for (const LatencyStats& s : report.rows) {
    if (s.path == path && s.transport == transport) return &s;
  }
  return nullptr;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The report parsed back: every key a reader of results/bench/*.json uses, in every row.
nlohmann::json parsed_with_every_key(const std::string& text) {
  nlohmann::json json;
  EXPECT_NO_THROW(json = nlohmann::json::parse(text)) << text;
  for (const char* key : {"benchmark", "measure", "mode", "rate_hz", "warmup", "samples", "block",
                          "timeout_s", "estimates_per_batch", "domain_id", "fifo_priority", "order",
                          "repeat", "seconds", "results", "ratios", "ratio_spread", "repeats"}) {
    EXPECT_TRUE(json.contains(key)) << key << " missing in\n" << text;
  }
  for (const auto& row : json.value("results", nlohmann::json::array())) {
    for (const char* key : {"path", "transport", "samples", "lost", "min_us", "mean_us", "stdev_us",
                            "p50_us", "p90_us", "p99_us", "p9999_us", "max_us", "host_p50_us"}) {
      EXPECT_TRUE(row.contains(key)) << key << " missing in " << row;
    }
  }
  for (const auto& ratio : json.value("ratios", nlohmann::json::array())) {
    for (const char* key : {"path", "transport", "p50", "p99", "p99_block_median"}) {
      EXPECT_TRUE(ratio.contains(key)) << key << " missing in " << ratio;
    }
  }
  return json;
}

// All 300 samples of a short run arrived, every statistic is finite and the percentiles rise.
void expect_every_sample_and_ordered(const LatencyStats& s) {
  EXPECT_EQ(s.samples, 300u);
  EXPECT_EQ(s.lost, 0u);
  for (double v : {s.min_us, s.mean_us, s.stdev_us, s.p50_us, s.p90_us, s.p99_us, s.p9999_us,
                   s.max_us, s.host_p50_us}) {
    EXPECT_TRUE(std::isfinite(v));
  }
  EXPECT_GT(s.min_us, 0.0);
  EXPECT_LE(s.p50_us, s.p99_us);
  EXPECT_LE(s.p99_us, s.max_us);
}

// A short ping-pong run on `transports` of a domain of its own: 50 warm-up batches, then
// 300 in blocks of 100, a timeout generous enough that a loaded CI machine loses nothing.
LatencyOptions short_ping_pong(std::vector<Transport> transports) {
  LatencyOptions options;
  options.plugin = EDGESTAMP_PLUGIN_PATH;
  options.transports = std::move(transports);
  options.rate_hz = 0.0;
  options.warmup = 50;
  options.samples = 300;
  options.block = 100;
  options.timeout_s = 5.0;
  options.domain_id = test::unique_domain_id();
  return options;
}

TEST(LatencyBench, ShortPingPongRunMeasuresBothPathsOverShmAndIntraprocessLosingNothing) {
  LatencyOptions options = short_ping_pong({Transport::kSharedMemory, Transport::kIntraprocess});
  const LatencyReport report = run_latency(options);

  EXPECT_EQ(report.estimates_per_batch, 3u);  // the embedded demo config's estimators
  ASSERT_EQ(report.rows.size(), 4u);
  for (const char* transport : {"shm", "intraprocess"}) {
    for (const char* path : {"raw", "pipeline"}) {
      const LatencyStats* s = row(report, path, transport);
      ASSERT_NE(s, nullptr) << path << " " << transport;
      SCOPED_TRACE(std::string(path) + " " + transport);
      expect_every_sample_and_ordered(*s);
      ASSERT_EQ(s->block_p99_us.size(), 3u);  // 300 samples in blocks of 100
      for (double v : s->block_p99_us) EXPECT_LE(v, s->max_us);
      EXPECT_LE(s->min_us, s->p50_us);
      EXPECT_LE(s->p50_us, s->p90_us);
      EXPECT_LE(s->p90_us, s->p99_us);
      EXPECT_LE(s->p99_us, s->p9999_us);
      EXPECT_LE(s->p9999_us, s->max_us);
      EXPECT_LE(s->min_us, s->mean_us);
      EXPECT_LE(s->mean_us, s->max_us);
    }
  }
  // The host reports its processing time in every estimate; the relay does none.
  EXPECT_GT(row(report, "pipeline", "shm")->host_p50_us, 0.0);
  EXPECT_EQ(row(report, "raw", "shm")->host_p50_us, 0.0);
  EXPECT_EQ(latency_ratios(report).size(), 2u);
  parsed_with_every_key(latency_json(report));
}

// --repeat N: the whole alternation N times on the same participants; each repeat's rows on
// their own, the pooled rows over all of them, and every ratio's median and range.
TEST(LatencyBench, RepeatRunsTheAlternationAgainAndReportsTheSpreadOfEachRatio) {
  LatencyOptions options = short_ping_pong({Transport::kSharedMemory});
  options.warmup = 20;
  options.samples = 100;
  options.block = 50;
  options.repeat = 3;
  const LatencyReport report = run_latency(options);

  ASSERT_EQ(report.repeat, 3u);
  ASSERT_EQ(report.repeats.size(), 3u);
  ASSERT_EQ(report.rows.size(), 2u);
  for (const LatencyStats& pooled : report.rows) {
    EXPECT_EQ(pooled.samples + pooled.lost, 300u) << pooled.path;
    EXPECT_EQ(pooled.block_p99_us.size(), 6u);  // 2 blocks of 50 per repeat
  }
  for (const std::vector<LatencyStats>& rows : report.repeats) {
    ASSERT_EQ(rows.size(), 2u);
    for (const LatencyStats& s : rows) {
      EXPECT_EQ(s.samples, 100u) << s.path;
      EXPECT_EQ(s.lost, 0u) << s.path;
      EXPECT_EQ(s.block_p99_us.size(), 2u);
    }
  }
  const std::vector<LatencyRatioSpread> spreads = latency_ratio_spreads(report);
  ASSERT_EQ(spreads.size(), 1u);
  EXPECT_EQ(spreads[0].path, "pipeline");
  for (const RatioSpread* s : {&spreads[0].p50, &spreads[0].p99, &spreads[0].p99_block_median}) {
    EXPECT_EQ(s->repeats, 3u);
    EXPECT_LE(s->min, s->median);
    EXPECT_LE(s->median, s->max);
    EXPECT_GT(s->min, 0.0);
  }
  const nlohmann::json json = parsed_with_every_key(latency_json(report));
  EXPECT_EQ(json["repeats"].size(), 3u);
  EXPECT_EQ(json["ratio_spread"][0]["p50"]["repeats"], 3);
}

TEST(LatencyBench, ARatiosSpreadIsMedianMinAndMaxOverTheRepeatsThatHaveIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const RatioSpread even = ratio_spread({1.2, 0.9, nan, 1.0, 1.1});
  EXPECT_EQ(even.repeats, 4u);
  EXPECT_DOUBLE_EQ(even.median, 1.05);
  EXPECT_DOUBLE_EQ(even.min, 0.9);
  EXPECT_DOUBLE_EQ(even.max, 1.2);
  EXPECT_DOUBLE_EQ(ratio_spread({3.0, 1.0, 2.0}).median, 2.0);
  const RatioSpread none = ratio_spread({nan});
  EXPECT_EQ(none.repeats, 0u);
  EXPECT_TRUE(std::isnan(none.median));
}

TEST(LatencyBench, ZeroCopyAddsAPipelineOnDataSharingThatLosesNothingAndLeavesNoSegment) {
  LatencyOptions options = short_ping_pong({Transport::kSharedMemory});
  options.zero_copy = true;
  const LatencyReport report = run_latency(options);

  ASSERT_EQ(report.rows.size(), 3u);
  for (const char* path : {"raw", "pipeline", "pipeline-zero-copy"}) {
    const LatencyStats* s = row(report, path, "shm");
    ASSERT_NE(s, nullptr) << path;
    SCOPED_TRACE(path);
    expect_every_sample_and_ordered(*s);
  }
  // The host computed the estimates it wrote into loaned samples.
  EXPECT_GT(row(report, "pipeline-zero-copy", "shm")->host_p50_us, 0.0);
  const std::vector<LatencyRatio> ratios = latency_ratios(report);
  ASSERT_EQ(ratios.size(), 2u);
  EXPECT_EQ(ratios[0].path, "pipeline");
  EXPECT_EQ(ratios[1].path, "pipeline-zero-copy");
  const nlohmann::json json = parsed_with_every_key(latency_json(report));
  ASSERT_EQ(json["results"].size(), 3u);
  EXPECT_EQ(json["results"][2]["path"], "pipeline-zero-copy");
  EXPECT_EQ(json["results"][2]["transport"], "shm");
  // Every entity is deleted with its path: the writers' pools are gone from /dev/shm.
  EXPECT_TRUE(test::own_datasharing_segments().empty()) << test::own_datasharing_segments().front();

  // The check above can see a pool: a zero-copy writer has one while it lives, a default
  // one never (keyed types, data-sharing off).
  for (bool zero_copy : {false, true}) {
    DdsSettings s;
    s.domain_id = options.domain_id;
    s.topic_prefix = "edgestamp/test/zero_copy_probe/";
    s.zero_copy = zero_copy;
    DdsContext dds(s, "edgestamp_zero_copy_probe", 1000.0);
    dds.create_writer(TopicKind::kEvents);
    EXPECT_EQ(test::own_datasharing_segments().empty(), !zero_copy) << zero_copy;
  }
  EXPECT_TRUE(test::own_datasharing_segments().empty());
}

// --profile low_latency: the pipeline on best-effort data-sharing with loans, beside a raw
// relay with the same QoS, loans and wake-up; ratios to both relays; nothing left in /dev/shm.
TEST(LatencyBench, TheLowLatencyProfileRunsBesideARawRelayOfTheSameQosLosingNothing) {
  LatencyOptions options = short_ping_pong({Transport::kSharedMemory, Transport::kIntraprocess});
  options.low_latency = true;
  const LatencyReport report = run_latency(options);

  ASSERT_EQ(report.rows.size(), 8u);
  for (const char* transport : {"shm", "intraprocess"}) {
    for (const char* path : {"raw", "pipeline", "raw-low_latency", "low_latency"}) {
      const LatencyStats* s = row(report, path, transport);
      ASSERT_NE(s, nullptr) << path << " " << transport;
      SCOPED_TRACE(std::string(path) + " " + transport);
      expect_every_sample_and_ordered(*s);
    }
    EXPECT_GT(row(report, "low_latency", transport)->host_p50_us, 0.0);
    EXPECT_EQ(row(report, "raw-low_latency", transport)->host_p50_us, 0.0);
  }
  std::vector<std::string> pairs;
  for (const LatencyRatio& r : latency_ratios(report)) {
    pairs.push_back(r.path + "/" + r.baseline + " " + r.transport);
  }
  EXPECT_EQ(pairs, (std::vector<std::string>{
                       "pipeline/raw shm", "low_latency/raw shm", "low_latency/raw-low_latency shm",
                       "pipeline/raw intraprocess", "low_latency/raw intraprocess",
                       "low_latency/raw-low_latency intraprocess"}));
  const nlohmann::json json = parsed_with_every_key(latency_json(report));
  EXPECT_EQ(json["ratios"][2]["baseline"], "raw-low_latency");
  EXPECT_TRUE(test::own_datasharing_segments().empty()) << test::own_datasharing_segments().front();
}

TEST(LatencyBench, ZeroCopyIsADdsSettingOffUnlessSetToABoolean) {
  const auto dds = [](const std::string& text) {
    return read_dds_settings(ConfigNode::from_string(text, "test.yaml"));
  };
  EXPECT_FALSE(read_dds_settings(std::nullopt).zero_copy);
  EXPECT_FALSE(dds("domain_id: 3").zero_copy);
  EXPECT_TRUE(dds("zero_copy: true").zero_copy);
  EXPECT_FALSE(dds("zero_copy: false").zero_copy);
  EXPECT_THROW(dds("zero_copy: sometimes"), Error);
}

TEST(LatencyBench, StatisticsAreNearestRankPercentiles) {
  std::vector<double> values;
  for (int i = 100; i >= 1; --i) values.push_back(i);  // unsorted on purpose
  const LatencyStats s = latency_stats("raw", "shm", values, 2, std::vector<double>(100, 0.5));
  EXPECT_EQ(s.samples, 100u);
  EXPECT_EQ(s.lost, 2u);
  EXPECT_EQ(s.min_us, 1.0);
  EXPECT_EQ(s.p50_us, 50.0);
  EXPECT_EQ(s.p90_us, 90.0);
  EXPECT_EQ(s.p99_us, 99.0);
  EXPECT_EQ(s.p9999_us, 100.0);
  EXPECT_EQ(s.max_us, 100.0);
  EXPECT_DOUBLE_EQ(s.mean_us, 50.5);
  EXPECT_NEAR(s.stdev_us, 29.011, 1e-3);
  EXPECT_EQ(s.host_p50_us, 0.5);
}

TEST(LatencyBench, JsonHoldsEveryRowAndRatioAndNullWhereNothingArrived) {
  LatencyReport report;
  report.rate_hz = 1000.0;
  report.order = "blocks";
  report.rows.push_back(latency_stats("raw", "udp", {10.0, 20.0}, 0, {0.0, 0.0}));
  report.rows.push_back(latency_stats("pipeline", "udp", {30.0, 40.0}, 0, {1.0, 2.0}));
  report.rows.push_back(latency_stats("raw", "shm", {}, 5, {}));
  report.rows.push_back(latency_stats("pipeline", "shm", {}, 5, {}));
  report.seconds = 1.0 / 3.0;
  const nlohmann::json json = parsed_with_every_key(latency_json(report));
  ASSERT_EQ(json["results"].size(), 4u);
  ASSERT_EQ(json["ratios"].size(), 2u);
  EXPECT_EQ(json["ratios"][0]["p50"], 3.0);             // 30 / 10
  EXPECT_EQ(json["ratios"][0]["p99"], 2.0);             // 40 / 20 (nearest rank of two: the larger)
  EXPECT_TRUE(json["results"][2]["p50_us"].is_null());  // nothing arrived: no NaN in JSON
  EXPECT_TRUE(json["ratios"][1]["p99"].is_null());
  EXPECT_EQ(json["results"][2]["lost"], 5);
  EXPECT_EQ(json["seconds"].get<double>(), 1.0 / 3.0);  // every digit: it reads back unchanged
}

TEST(LatencyBench, BlockPairRatioIsTheMedianOfPerBlockRatiosAndIgnoresOneStalledBlock) {
  LatencyReport report;
  report.rows.push_back(latency_stats("raw", "shm", {10.0, 20.0}, 0, {0.0, 0.0}));
  report.rows.push_back(latency_stats("pipeline", "shm", {10.0, 20.0}, 0, {0.0, 0.0}));
  report.rows[0].block_p99_us = {100.0, 100.0, 100.0, 100.0};
  // One block of the pipeline hit a 5 ms stall; another received nothing.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  report.rows[1].block_p99_us = {110.0, 5000.0, 90.0, nan};
  const std::vector<LatencyRatio> ratios = latency_ratios(report);
  ASSERT_EQ(ratios.size(), 1u);
  EXPECT_DOUBLE_EQ(ratios[0].p99_block_median, 1.1);  // median of 0.9, 1.1, 50
  EXPECT_EQ(nlohmann::json::parse(latency_json(report))["ratios"][0]["p99_block_median"],
            ratios[0].p99_block_median);
  report.rows[1].block_p99_us.clear();
  EXPECT_TRUE(std::isnan(latency_ratios(report)[0].p99_block_median));
}

// The benchmarks' embedded config is examples/demo.yaml's card and estimators, word for word.
TEST(LatencyBench, TheEmbeddedDemoConfigIsExamplesDemoYaml) {
  std::ifstream in(std::string(EDGESTAMP_SOURCE_DIR) + "/examples/demo.yaml");
  std::ostringstream demo;
  demo << in.rdbuf();
  EXPECT_TRUE(contains(demo.str(), std::string(demo_config_text())))
      << "examples/demo.yaml no longer holds benchmarks/dds/demo_config.cpp's text";
  const RuntimeConfig config = load_runtime_config(benchmark_config(""));
  ASSERT_EQ(config.estimators.size(), 3u);
  EXPECT_EQ(config.estimators[2].spec.name, "ts_skip3");
}

}  // namespace
}  // namespace edgestamp
