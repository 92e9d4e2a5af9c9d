#include "trajectory_events.hpp"

#include <algorithm>
#include <cmath>

namespace edgestamp::test {

std::vector<Estimate> run(Estimator& estimator, const std::vector<sim::Batch>& batches) {
  std::vector<Estimate> estimates;
  estimates.reserve(batches.size());
  for (const sim::Batch& batch : batches) estimates.push_back(estimator.update(batch.view()));
  return estimates;
}

bool near_relative(double a, double b, double tolerance, double floor) {
  return std::fabs(a - b) <= tolerance * std::max(std::fabs(b), floor);
}

}  // namespace edgestamp::test
