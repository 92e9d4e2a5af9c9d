// `edgestamp scale` as a library. As for the latency benchmark, nothing here gates on a time:
// a short run must count every batch and estimate and give consistent statistics; the
// histogram and the search are checked on known inputs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/benchmarks/scale_bench.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/percentile.hpp"
#include "edgestamp/msg/edgestamp_types.h"

// Sanitizer builds run 2-15x slower: a real-time run then measures the instrumentation, and
// loses batches to it (the keep-last history overflows), so the runs are skipped there.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define EDGESTAMP_SLOW_BUILD 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define EDGESTAMP_SLOW_BUILD 1
#endif
#endif
#ifdef EDGESTAMP_SLOW_BUILD
#define SKIP_IN_SLOW_BUILDS() GTEST_SKIP() << "real-time run: not meaningful under a sanitizer"
#else
#define SKIP_IN_SLOW_BUILDS() (void)0
#endif

namespace edgestamp {
namespace {

ScaleOptions short_options() {
  ScaleOptions o;
  o.plugin = EDGESTAMP_PLUGIN_PATH;
  o.rates_hz = {1000.0};
  // Small K: on a loaded 2-vCPU machine 16 axes at 1 kHz already outrun the reliable
  // pipeline (the benchmark's finding, not a property to test); 4 leave ample headroom.
  o.axes = {2, 4};
  o.seconds = 1.0;
  o.warmup_s = 0.2;
  o.domain_id = test::unique_domain_id();  // the topics carry the pid as well
  return o;
}

void expect_ordered(const Distribution& d, const char* what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(std::isfinite(d.p50_us) && std::isfinite(d.p99_us) && std::isfinite(d.max_us) &&
              std::isfinite(d.mean_us));
  EXPECT_GE(d.p50_us, 0.0);
  EXPECT_LE(d.p50_us, d.p99_us);
  EXPECT_LE(d.p99_us, d.max_us);
  EXPECT_LE(d.mean_us, d.max_us);
}

TEST(ScaleBench, ShortRunsCountEveryBatchAndEstimateWithConsistentTimes) {
  SKIP_IN_SLOW_BUILDS();
  std::vector<std::size_t> seen;
  ScaleOptions o = short_options();
  o.on_run = [&seen](const ScaleRun& r) { seen.push_back(r.axes); };
  const ScaleReport report = run_scale(o);

  EXPECT_EQ(seen, (std::vector<std::size_t>{2, 4}));
  EXPECT_EQ(report.estimators, 3u);  // the embedded demo config: naive, σ = 0, σ = 3
  EXPECT_EQ(report.transport, "shm");
  ASSERT_EQ(report.runs.size(), 2u);
  for (const ScaleRun& r : report.runs) {
    SCOPED_TRACE("K = " + std::to_string(r.axes));
    const double expected = static_cast<double>(r.axes) * 1000.0 * 1.0;
    EXPECT_NEAR(static_cast<double>(r.batches), expected, 0.02 * expected);
    EXPECT_EQ(r.estimates, 3 * r.batches);
    EXPECT_TRUE(r.completed);
    EXPECT_EQ(r.card_periods, 1200u);  // warm-up and window
    EXPECT_EQ(r.lost, 0u);
    EXPECT_EQ(r.duplicates, 0u);
    EXPECT_EQ(r.failures, 0u);
    EXPECT_TRUE(r.with_consumer);
    EXPECT_EQ(r.written, 3u * r.axes * 1200u);  // every batch of the run, warm-up included
    // The extra consumer only times delivery; losslessness is asserted by the node tests.
    EXPECT_LE(r.received, r.written);
    EXPECT_GT(r.received, 0u);
    EXPECT_LE(r.host_misses, r.batches);
    expect_ordered(r.process, "process");
    expect_ordered(r.host, "host");
    expect_ordered(r.deliver, "deliver");
    expect_ordered(r.done, "done");
    expect_ordered(r.consumer, "consumer");
    EXPECT_LE(r.process.p50_us, r.host.max_us);  // the host's time includes processing
    EXPECT_NEAR(r.seconds, 1.0, 0.1);
    for (double v : {r.cpu_pct, r.card_pct, r.host_pct, r.consumer_pct, r.take_pct, r.process_pct,
                     r.write_pct}) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GE(v, 0.0);
    }
    EXPECT_GT(r.cpu_pct, 0.0);
    // Threads of the process cannot use more CPU than the process.
    EXPECT_LE(r.card_pct + r.host_pct + r.consumer_pct, r.cpu_pct * 1.05 + 1.0);
  }
}

TEST(ScaleBench, PerPeriodFramesCountEveryAxisBatchAndEstimate) {
  SKIP_IN_SLOW_BUILDS();
  ScaleOptions o = short_options();
  o.samples = SampleLayout::kPerPeriod;
  o.axes = {8};
  const ScaleReport report = run_scale(o);
  EXPECT_EQ(report.samples, "per_period");
  ASSERT_EQ(report.runs.size(), 1u);
  const ScaleRun& r = report.runs[0];
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.batches, 8u * 1000u);  // every axis of every frame in the window
  EXPECT_EQ(r.estimates, 3 * r.batches);
  EXPECT_EQ(r.written, 3u * 8u * 1200u);
  EXPECT_EQ(r.lost + r.duplicates + r.failures, 0u);
  EXPECT_LE(r.received, r.written);
  EXPECT_GT(r.received, 0u);
  EXPECT_LE(r.host_misses, r.batches);
  expect_ordered(r.process, "process");
  expect_ordered(r.consumer, "consumer");
}

TEST(ScaleBench, TheLowLatencyProfileRunsFramesOnCopiesAndAxesOnLoans) {
  SKIP_IN_SLOW_BUILDS();
  // The config's profile, frames asked for on the command line: the profile gives frames no
  // loans (they hold sequences), which Fast DDS refused when the per-axis choice was kept.
  ScaleOptions frames = short_options();
  frames.overrides = {"dds.profile=low_latency"};
  frames.samples = SampleLayout::kPerPeriod;
  frames.axes = {8};
  const auto expect_one_clean_low_latency_run = [](const ScaleReport& report) {
    EXPECT_EQ(report.profile, "low_latency");
    ASSERT_EQ(report.runs.size(), 1u);
    EXPECT_TRUE(report.runs[0].completed);
    EXPECT_EQ(report.runs[0].failures, 0u);
    EXPECT_GT(report.runs[0].batches, 0u);
  };
  expect_one_clean_low_latency_run(run_scale(frames));
  // --profile: its QoS over the demo config's explicit reliable ones, per axis on loans.
  ScaleOptions axes = short_options();
  axes.profile = DdsProfile::kLowLatency;
  axes.axes = {2};
  expect_one_clean_low_latency_run(run_scale(axes));
  // An explicit zero_copy cannot be turned into frames: one line naming the key.
  ScaleOptions explicit_loans = short_options();
  explicit_loans.overrides = {"dds.zero_copy=true"};
  explicit_loans.samples = SampleLayout::kPerPeriod;
  try {
    run_scale(explicit_loans);
    ADD_FAILURE() << "zero_copy with --samples per_period ran";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dds.zero_copy"), std::string::npos) << e.what();
  }
}

TEST(ScaleBench, WithoutConsumerTheHostStillWritesEveryEstimate) {
  SKIP_IN_SLOW_BUILDS();
  ScaleOptions o = short_options();
  o.axes = {4};
  o.seconds = 0.5;
  o.consumer = false;
  const ScaleReport report = run_scale(o);
  ASSERT_EQ(report.runs.size(), 1u);
  const ScaleRun& r = report.runs[0];
  EXPECT_EQ(r.batches, 4u * 500u);
  EXPECT_EQ(r.estimates, 3 * r.batches);
  EXPECT_FALSE(r.with_consumer);
  EXPECT_EQ(r.received, 0u);
  EXPECT_TRUE(std::isnan(r.consumer.p50_us));  // not measured
  EXPECT_EQ(r.lost + r.duplicates + r.failures, 0u);
}

TEST(ScaleBench, RefusesOptionsItCannotRun) {
  ScaleOptions o = short_options();
  o.axes = {0};
  EXPECT_THROW(run_scale(o), Error);
  o.axes = {kScaleInstanceLimit / 3 + 1};  // more estimate instances than a topic holds
  EXPECT_THROW(run_scale(o), Error);
  o = short_options();
  o.seconds = 0.0;
  EXPECT_THROW(run_scale(o), Error);
  o = short_options();
  o.rates_hz = {-1.0};
  EXPECT_THROW(run_scale(o), Error);
  o = short_options();
  o.allowed_misses = 1.0;
  EXPECT_THROW(run_scale(o), Error);
  o = short_options();
  o.transport = Transport::kIntraprocess;  // see ScaleOptions::transport
  EXPECT_THROW(run_scale(o), Error);
  o = short_options();
  o.samples = SampleLayout::kPerPeriod;
  o.axes = {msg::MAX_FRAME_AXES + 1};  // more than a frame holds
  EXPECT_THROW(run_scale(o), Error);
}

TEST(ScaleBench, TheCriterionIsNoMissUnlessAFractionIsAllowedAndNeverALoss) {
  ScaleRun r;
  r.batches = 10000;
  r.card_periods = 1000;
  EXPECT_TRUE(r.passed());
  r.host_misses = 1;  // one late estimate set in the whole run fails it ...
  EXPECT_FALSE(r.passed());
  r.allowed_misses = 1e-4;  // ... unless the fraction allows it
  EXPECT_TRUE(r.passed());
  r.card_missed = 1;  // 1 of 1000 periods > 1e-4
  EXPECT_FALSE(r.passed());
  r.card_missed = 0;
  r.lost = 1;  // losses are never allowed
  EXPECT_FALSE(r.passed());
  r.lost = 0;
  r.with_consumer = true;
  r.written = 3;
  r.received = 2;  // the consumer only times delivery (best-effort may drop estimates)
  EXPECT_TRUE(r.passed());
  r.completed = false;
  EXPECT_FALSE(r.passed());
}

TEST(ScaleBench, HistogramPercentilesAreWithinTheBucketResolution) {
  TimeHistogram h;
  EXPECT_TRUE(std::isnan(h.percentile_us(0.5)));
  EXPECT_TRUE(std::isnan(h.max_us()));
  for (long long us = 1000; us >= 1; --us) h.add(us * 1000);  // 1 .. 1000 us, unsorted
  h.add(-5);                                                  // clamped to 0
  EXPECT_EQ(h.count(), 1001u);
  EXPECT_NEAR(h.percentile_us(0.50), 500.0, 500.0 / 64);
  EXPECT_NEAR(h.percentile_us(0.99), 990.0, 990.0 / 64);
  EXPECT_EQ(h.max_us(), 1000.0);
  EXPECT_EQ(h.percentile_us(1.0), 1000.0);  // a bucket's upper end, capped at the maximum
  EXPECT_NEAR(h.mean_us(), 500500.0 / 1001.0, 1e-9);
  TimeHistogram small;
  for (long long ns : {3, 7, 63}) small.add(ns);  // below 64 ns every value is its own bucket
  EXPECT_EQ(small.percentile_us(0.5), 0.007);
  EXPECT_EQ(small.max_us(), 0.063);
}

// The histogram's percentile is the nearest rank of edgestamp/core/percentile.hpp, to within
// its buckets: never below the exact sample, less than 1/64 above it, exact below 64 ns.
TEST(ScaleBench, HistogramApproximatesTheSameNearestRankAsTheOtherPercentiles) {
  TimeHistogram h;
  std::vector<double> sorted_us;
  for (long long ns = 1; ns <= 100'000; ns = ns * 3 / 2 + 1) {
    h.add(ns);
    sorted_us.push_back(static_cast<double>(ns) / 1e3);
  }
  for (double p : {0.0, 0.1, 0.5, 0.9, 0.99, 1.0}) {
    SCOPED_TRACE(p);
    const double exact = percentile_of_sorted(sorted_us, p);
    EXPECT_GE(h.percentile_us(p), exact);
    EXPECT_LT(h.percentile_us(p), exact * (1.0 + 1.0 / 64.0));
    if (exact < 0.064) {
      EXPECT_EQ(h.percentile_us(p), exact);
    }
  }
}

TEST(ScaleBench, JsonHoldsTheSettingsEveryRunAndSearchAndNullWhereNotMeasured) {
  ScaleReport report;
  report.estimators = 3;
  report.transport = "shm";
  report.samples = "per_axis";
  report.seconds = 30.0;
  report.wall_s = 1.0 / 3.0;
  ScaleRun run;
  run.rate_hz = 1000.0;
  run.axes = 64;
  run.batches = 123'456'789'012ULL;  // more than a float's 24 bits: read back exactly
  run.host = {1.25, 2.5, 7.0, 1.5};
  run.consumer = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};  // no consumer
  report.runs.push_back(run);
  report.searches.push_back({4000.0, 128, 256});
  const nlohmann::json json = nlohmann::json::parse(scale_json(report));
  for (const char* key : {"benchmark", "estimators", "transport", "samples", "profile", "cpu",
                          "card_cpu", "fifo_priority", "consumer", "seconds", "warmup_s",
                          "allowed_misses", "domain_id", "wall_s", "runs", "searches"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json["benchmark"], "edgestamp scale");
  EXPECT_EQ(json["wall_s"].get<double>(), 1.0 / 3.0);
  ASSERT_EQ(json["runs"].size(), 1u);
  const nlohmann::json& r = json["runs"][0];
  EXPECT_EQ(r["axes"], 64);
  EXPECT_EQ(r["batches"].get<std::uint64_t>(), 123'456'789'012ULL);
  EXPECT_EQ(r["host_us"]["p99"], 2.5);
  EXPECT_EQ(r["host_us"]["mean"], 1.5);
  EXPECT_TRUE(r["consumer_us"]["p50"].is_null());
  EXPECT_EQ(r["passed"], run.passed());
  EXPECT_EQ(r["completed"], true);
  for (const char* key :
       {"process_us", "deliver_us", "done_us", "cpu_pct", "write_pct", "host_us_per_axis_period"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  ASSERT_EQ(json["searches"].size(), 1u);
  EXPECT_EQ(json["searches"][0]["largest_passed"], 128);
  EXPECT_EQ(json["searches"][0]["smallest_failed"], 256);
}

// 256 axes at 1 kHz with the process at 80 % of a core, the card at 30 % and the consumer at
// 10 %: the host and Fast DDS use 40 % of a core for 256 000 axis-periods a second, 1.5625 us.
TEST(ScaleBench, HostCpuPerAxisAndPeriodLeavesOutTheCardAndTheConsumer) {
  ScaleRun r;
  r.rate_hz = 1000.0;
  r.axes = 256;
  r.cpu_pct = 80.0;
  r.card_pct = 30.0;
  r.consumer_pct = 10.0;
  r.with_consumer = true;
  EXPECT_DOUBLE_EQ(r.host_us_per_axis_period(), 1.5625);
  r.with_consumer = false;  // then nothing was the consumer's
  EXPECT_DOUBLE_EQ(r.host_us_per_axis_period(), 50.0 / 100.0 * 1e6 / 256000.0);
}

TEST(ScaleBench, SearchDoublesUntilARunFailsAndHalvesWhenTheFirstFails) {
  std::vector<std::size_t> tried;
  const auto up_to = [&tried](std::size_t limit) {
    return [&tried, limit](std::size_t k) {
      tried.push_back(k);
      return k <= limit;
    };
  };
  ScaleSearch s = find_max_axes(1000.0, 16, 1024, up_to(100));
  EXPECT_EQ(s.largest_passed, 64u);
  EXPECT_EQ(s.smallest_failed, 128u);
  EXPECT_EQ(tried, (std::vector<std::size_t>{16, 32, 64, 128}));

  tried.clear();
  s = find_max_axes(4000.0, 16, 1024, up_to(5));
  EXPECT_EQ(s.largest_passed, 4u);
  EXPECT_EQ(s.smallest_failed, 8u);
  EXPECT_EQ(tried, (std::vector<std::size_t>{16, 8, 4}));

  tried.clear();
  s = find_max_axes(1000.0, 16, 1024, up_to(1u << 20));
  EXPECT_EQ(s.largest_passed, 1024u);
  EXPECT_EQ(s.smallest_failed, 0u);  // the limit, not a failure, ended it
  EXPECT_EQ(tried.back(), 1024u);
  EXPECT_EQ(s.rate_hz, 1000.0);
}

}  // namespace
}  // namespace edgestamp
