// The one percentile of edgestamp: `edgestamp monitor`, `edgestamp latency` and `edgestamp
// scale` all report "p50" and "p99" by this definition, so their numbers compare.
//
// Nearest rank: the p-percentile of n samples is the smallest sample with at least a
// fraction p of all samples at or below it, i.e. the sample of 1-based rank ceil(p * n) in
// ascending order (rank 1 for p = 0). It is always a value that was measured, never an
// interpolation between two, so a p99 of latencies is a latency some sample really had.
// p50 of an even count is the lower of the two middle samples. p outside [0, 1] (or NaN)
// is clamped to it: p <= 0 is the minimum, p >= 1 the maximum.
//
// A histogram that keeps no samples (scale's TimeHistogram) finds the bucket holding the
// sample of percentile_rank(n, p): an approximation of the same definition, to its buckets'
// resolution.
#pragma once

#include <cstddef>
#include <span>

namespace edgestamp {

// The 1-based rank of the p-percentile among n samples: ceil(p * n) within 1..n (0 if n = 0).
std::size_t percentile_rank(std::size_t n, double p);

// The p-percentile of samples sorted ascending. NaN when there are none.
double percentile_of_sorted(std::span<const double> sorted, double p);

// The p-percentile of unsorted samples, which it reorders (std::nth_element: O(n), no
// allocation). NaN when there are none.
double percentile(std::span<double> values, double p);

}  // namespace edgestamp
