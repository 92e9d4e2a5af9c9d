// Test helpers: run an estimator over simulated batches, and compare with tolerances.
#pragma once

#include <vector>

#include "edgestamp/estimator.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"

namespace edgestamp::test {

std::vector<Estimate> run(Estimator& estimator, const std::vector<sim::Batch>& batches);

// |a - b| <= tolerance * max(|b|, floor): relative error, with an absolute floor near zero.
bool near_relative(double a, double b, double tolerance, double floor = 1.0);

}  // namespace edgestamp::test
