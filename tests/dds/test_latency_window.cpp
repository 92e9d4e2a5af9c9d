// The monitor's latency samples stay bounded however long nobody reads them.
#include <gtest/gtest.h>

#include <vector>

#include "edgestamp/core/percentile.hpp"
#include "edgestamp/dds/latency_window.hpp"

namespace edgestamp {
namespace {

TEST(LatencyWindow, KeepsAtMostItsCapacityAndTheNewestSamples) {
  LatencyWindow window(1000);
  for (int i = 0; i < 250'000; ++i) window.add(i < 249'000 ? 1.0 : 500.0);
  EXPECT_EQ(window.size(), 1000u);
  EXPECT_EQ(window.seen(), 250'000u);
  // Only the newest 1000 are kept: all of them 500.
  EXPECT_DOUBLE_EQ(window.percentile(0.5), 500.0);
  window.clear();
  EXPECT_EQ(window.size(), 0u);
  EXPECT_DOUBLE_EQ(window.percentile(0.99), 0.0);
}

TEST(LatencyWindow, PercentilesOfAFullWindowAreExact) {
  LatencyWindow window;
  for (int i = 1; i <= 101; ++i) window.add(static_cast<double>(i));
  EXPECT_DOUBLE_EQ(window.percentile(0.5), 51.0);
  EXPECT_DOUBLE_EQ(window.percentile(0.99), 100.0);
  EXPECT_DOUBLE_EQ(window.percentile(1.0), 101.0);
}

// `edgestamp monitor` and `edgestamp latency` report the same p50 and p99 of the same samples.
TEST(LatencyWindow, PercentilesAreTheNearestRanksLatencyReports) {
  LatencyWindow window;
  const std::vector<double> sorted{10.0, 20.0, 30.0, 40.0};
  for (double v : {40.0, 10.0, 30.0, 20.0}) window.add(v);
  for (double p : {0.0, 0.25, 0.5, 0.75, 0.99, 1.0}) {
    EXPECT_EQ(window.percentile(p), percentile_of_sorted(sorted, p)) << p;
  }
  EXPECT_EQ(window.percentile(0.5), 20.0);  // the lower middle sample, not 30 nor 25
}

}  // namespace
}  // namespace edgestamp
