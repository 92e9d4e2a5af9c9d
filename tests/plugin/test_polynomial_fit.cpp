// The least-squares fit on its own: exact on polynomial data, refuses degenerate windows.
#include <gtest/gtest.h>

#include <array>

#include "polynomial_fit.hpp"

namespace edgestamp {
namespace {

static_assert(kMaxFitOrder == 4, "fit_polynomial dispatches orders 1..4");

TEST(PolynomialFit, RecoversEachOrderAtTheSampleInstant) {
  // x(tau) = 3 - 2 tau + 5 tau^2 - 7 tau^3 + 11 tau^4, sampled before tau = 0.
  const std::array<double, 5> c{3.0, -2.0, 5.0, -7.0, 11.0};
  for (std::uint32_t order = 1; order <= 4; ++order) {
    std::array<double, 12> tau{};
    std::array<double, 12> x{};
    for (std::size_t i = 0; i < tau.size(); ++i) {
      tau[i] = -(0.1 + 0.37 * static_cast<double>(i));
      double p = 0.0;
      for (std::uint32_t j = order + 1; j-- > 0;) p = p * tau[i] + c[j];
      x[i] = p;
    }
    PolynomialAtZero fit{};
    ASSERT_TRUE(fit_polynomial(order, tau.data(), x.data(), 12, fit)) << "order " << order;
    EXPECT_NEAR(fit.position, c[0], 1e-12 * 3.0) << "order " << order;
    EXPECT_NEAR(fit.velocity, c[1], 1e-9 * 2.0) << "order " << order;
    EXPECT_NEAR(fit.acceleration, order >= 2 ? 2.0 * c[2] : 0.0, 1e-9 * 10.0) << order;
  }
}

TEST(PolynomialFit, LeastSquaresThroughNoisyLineIsTheRegressionLine) {
  // Symmetric residuals +-e around x = 1 + 2 tau leave the regression line unchanged.
  const std::array<double, 4> tau{-4.0, -3.0, -2.0, -1.0};
  const std::array<double, 4> x{1 - 8 + 0.1, 1 - 6 - 0.1, 1 - 4 - 0.1, 1 - 2 + 0.1};
  PolynomialAtZero fit{};
  ASSERT_TRUE(fit_polynomial(1, tau.data(), x.data(), 4, fit));
  EXPECT_NEAR(fit.position, 1.0, 1e-12);
  EXPECT_NEAR(fit.velocity, 2.0, 1e-12);
}

TEST(PolynomialFit, RefusesTooFewDistinctTimes) {
  const std::array<double, 4> tau{-1e-3, -1e-3, -2e-3, -2e-3};
  const std::array<double, 4> x{1.0, 2.0, 3.0, 4.0};
  PolynomialAtZero fit{};
  EXPECT_FALSE(fit_polynomial(2, tau.data(), x.data(), 4, fit));  // 2 distinct < 3
  EXPECT_TRUE(fit_polynomial(1, tau.data(), x.data(), 4, fit));
  EXPECT_FALSE(fit_polynomial(2, tau.data(), x.data(), 2, fit));  // n < order + 1
  EXPECT_FALSE(fit_polynomial(5, tau.data(), x.data(), 4, fit));  // unsupported order
}

}  // namespace
}  // namespace edgestamp
