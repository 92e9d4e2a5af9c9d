#include "edgestamp/core/percentile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace edgestamp {

std::size_t percentile_rank(std::size_t n, double p) {
  if (n == 0) return 0;
  if (!(p > 0.0)) return 1;  // also NaN
  if (p >= 1.0) return n;
  const double exact = p * static_cast<double>(n);
  // A p that is a whole rank in decimal can land one rounding step above it in binary
  // (0.07 x 100 = 7.000000000000001): that is rank 7, not 8.
  const double rank = std::ceil(exact - exact * 1e-12);
  return std::clamp(static_cast<std::size_t>(std::max(rank, 1.0)), std::size_t{1}, n);
}

double percentile_of_sorted(std::span<const double> sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  return sorted[percentile_rank(sorted.size(), p) - 1];
}

double percentile(std::span<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::ptrdiff_t>(percentile_rank(values.size(), p) - 1);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

}  // namespace edgestamp
