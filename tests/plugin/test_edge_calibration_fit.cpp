// The learning fit of the online edge calibration (edge_calibration_fit.hpp) against an
// independent least-squares solution: the same model (a quartic in time plus one constant
// per edge type) solved by Householder QR of the design matrix, not by the normal equations.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "edge_calibration_fit.hpp"

namespace edgestamp {
namespace {

using edge_fit::kPolynomialTerms;
using edge_fit::kTerms;

struct Reference {
  double a_at_zero;
  double b_at_zero;
  double a_square_sum;
};

// x(tau) = p(tau) + c_type, with the type constants' gauge of fit_two (type 0 carries none:
// a column per type 1..3, its indicator minus type 0's).
Reference solve_by_qr(const double* tau, const double* a, const double* b, const std::uint8_t* type,
                      int n) {
  Eigen::MatrixXd design(n, kTerms);
  Eigen::VectorXd va(n), vb(n);
  for (int i = 0; i < n; ++i) {
    double power = 1.0;
    for (int k = 0; k < kPolynomialTerms; ++k) {
      design(i, k) = power;
      power *= tau[i];
    }
    for (int c = 1; c < 4; ++c) {
      design(i, kPolynomialTerms + c - 1) = (type[i] == c ? 1.0 : 0.0) - (type[i] == 0 ? 1.0 : 0.0);
    }
    va[i] = a[i];
    vb[i] = b[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  const Eigen::VectorXd qa = qr.solve(va);
  const Eigen::VectorXd qb = qr.solve(vb);
  return {qa[0], qb[0], (design * qa - va).squaredNorm()};
}

TEST(EdgeCalibrationFit, AgreesWithAnIndependentLeastSquaresSolution) {
  // 200 windows of 32 events of a smooth motion with edge errors, as learn_window builds them:
  // times around the left-out middle event, positions relative to its edge.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    constexpr int kPoints = 32;
    std::array<double, kPoints> tau{}, a{}, b{};
    std::array<std::uint8_t, kPoints> type{};
    const double speed = 200.0 + 5000.0 * (1.0 + uniform(random));  // counts/s
    const double accel = 2e4 * uniform(random);
    const std::array<double, 4> type_offset{0.0, 0.05 * uniform(random), 0.05 * uniform(random),
                                            0.05 * uniform(random)};
    std::size_t point = 0;
    for (int e = -16; e <= 16; ++e) {
      if (e == 0) continue;  // the middle event is left out
      // The time of edge e on x = v t + a t^2 / 2, with the edge's error.
      const double x = static_cast<double>(e);
      const double t = (std::sqrt(speed * speed + 2.0 * accel * x) - speed) / accel;
      tau[point] = std::isfinite(t) ? t : x / speed;
      type[point] = static_cast<std::uint8_t>((e + 64) % 4);
      a[point] = x + type_offset[type[point]] + 0.01 * uniform(random);
      b[point] = a[point] + 0.003 * uniform(random);
      ++point;
    }
    edge_fit::TwoFits fits{};
    ASSERT_TRUE(edge_fit::fit_two(tau.data(), a.data(), b.data(), type.data(), kPoints, 4, fits))
        << "trial " << trial;
    const Reference reference = solve_by_qr(tau.data(), a.data(), b.data(), type.data(), kPoints);
    // Normal equations against QR: they differ by the normal equations' condition (the times
    // are scaled onto [-1, 1] first) times the rounding, far below an edge error.
    EXPECT_NEAR(fits.a_at_zero, reference.a_at_zero, 1e-9) << "trial " << trial;
    EXPECT_NEAR(fits.b_at_zero, reference.b_at_zero, 1e-9) << "trial " << trial;
    EXPECT_NEAR(fits.a_square_sum, reference.a_square_sum, 1e-9 + 1e-6 * reference.a_square_sum)
        << "trial " << trial;
  }
}

TEST(EdgeCalibrationFit, RefusesAWindowThatDoesNotDetermineEveryTerm) {
  // Every event of one type: the other types' constants are not determined.
  std::array<double, 16> tau{}, x{};
  std::array<std::uint8_t, 16> type{};
  for (int i = 0; i < 16; ++i) {
    tau[static_cast<std::size_t>(i)] = 1e-3 * (i - 8);
    x[static_cast<std::size_t>(i)] = 4.0 * (i - 8);
  }
  edge_fit::TwoFits fits{};
  EXPECT_FALSE(edge_fit::fit_two(tau.data(), x.data(), x.data(), type.data(), 16, 4, fits));
  // Five points for eight terms.
  for (int i = 0; i < 5; ++i) type[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i % 4);
  EXPECT_FALSE(edge_fit::fit_two(tau.data(), x.data(), x.data(), type.data(), 5, 4, fits));
}

}  // namespace
}  // namespace edgestamp
