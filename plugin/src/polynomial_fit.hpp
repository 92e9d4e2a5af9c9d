// Least-squares polynomial through the selected events, evaluated with its first two
// derivatives at the controller sample instant (eq. (4) of Merry et al. and the
// extrapolation after it). Fixed-size Eigen types only: nothing is allocated.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

struct PolynomialAtZero {
  double position;      // p(0)
  double velocity;      // p'(0)
  double acceleration;  // p''(0)
};

// p(tau) = sum_j q[j] u^j with u = (tau - centre_s) / half_span_s: the fitted polynomial in
// the centred, scaled time it was solved in.
struct FittedPolynomial {
  std::uint32_t order = 0;
  double centre_s = 0.0;
  double half_span_s = 1.0;
  std::array<double, kMaxFitOrder + 1> q{};
};

// Position, velocity and acceleration at time tau_s, by Horner's rule with derivatives.
inline PolynomialAtZero evaluate(const FittedPolynomial& p, double tau_s) {
  const double u0 = (tau_s - p.centre_s) / p.half_span_s;
  double value = 0.0;
  double slope = 0.0;
  double curvature = 0.0;
  for (std::uint32_t j = p.order + 1; j-- > 0;) {
    curvature = curvature * u0 + 2.0 * slope;
    slope = slope * u0 + value;
    value = value * u0 + p.q[j];
  }
  return {value, slope / p.half_span_s, curvature / (p.half_span_s * p.half_span_s)};
}

namespace detail {

// Smallest pivot of the normal equations, relative to the largest, that we still trust.
inline constexpr double kRankTolerance = 1e-12;

// The centre and half-span of n times: u = (tau - centre_s) / half_span_s maps them onto
// [-1, 1], where monomials are far less collinear than on [0, span]. False when all times
// are equal (nothing to fit through).
struct TimeScale {
  double centre_s;
  double half_span_s;
};
inline bool scale_times(const double* tau_s, std::uint32_t n, TimeScale& out) {
  // Comparisons instead of std::fmin and std::fmax, whose library calls were 7 % of a
  // calibrating update: the same for every finite input (the sign of a zero end cannot change
  // the centre or the half-span). A NaN time is refused either way (half-span NaN here;
  // before, a NaN Gram matrix).
  double tau_min = tau_s[0];
  double tau_max = tau_s[0];
  for (std::uint32_t i = 1; i < n; ++i) {
    const double tau = tau_s[i];
    tau_min = tau < tau_min ? tau : tau_min;
    tau_max = tau > tau_max ? tau : tau_max;
  }
  out = {0.5 * (tau_min + tau_max), 0.5 * (tau_max - tau_min)};
  return out.half_span_s > 0.0;
}

template <int Order>
bool fit_fixed_order(const double* tau_s, const double* x, std::uint32_t n, FittedPolynomial& out) {
  using Vector = Eigen::Matrix<double, Order + 1, 1>;
  using Matrix = Eigen::Matrix<double, Order + 1, Order + 1>;

  // The paper moves t = 0 to the sample instant; we also centre and scale the window onto
  // u in [-1, 1], which keeps the normal equations well conditioned for every order <= 4.
  TimeScale scale{};
  if (!scale_times(tau_s, n, scale)) return false;
  const double centre_s = scale.centre_s;
  const double half_span_s = scale.half_span_s;

  Matrix gram = Matrix::Zero();
  Vector rhs = Vector::Zero();
  for (std::uint32_t i = 0; i < n; ++i) {
    const double u = (tau_s[i] - centre_s) / half_span_s;
    Vector phi;
    phi[0] = 1.0;
    for (int j = 1; j <= Order; ++j) phi[j] = phi[j - 1] * u;
    gram.noalias() += phi * phi.transpose();
    rhs.noalias() += phi * x[i];
  }

  const Eigen::LDLT<Matrix> ldlt(gram);
  if (ldlt.info() != Eigen::Success) return false;
  const auto pivots = ldlt.vectorD();
  if (!(pivots.minCoeff() > kRankTolerance * pivots.maxCoeff())) return false;
  const Vector q = ldlt.solve(rhs);

  if (!q.allFinite()) return false;
  out.order = Order;
  out.centre_s = centre_s;
  out.half_span_s = half_span_s;
  for (int j = 0; j <= Order; ++j) out.q[static_cast<std::size_t>(j)] = q[j];
  return true;
}

}  // namespace detail

// Fits x(tau) of the given order (1..kMaxFitOrder) through n >= order + 1 points, tau in
// seconds. False when the points do not determine the polynomial (too few distinct times);
// `out` is then unspecified.
inline bool fit_polynomial(std::uint32_t order, const double* tau_s, const double* x,
                           std::uint32_t n, FittedPolynomial& out) {
  if (n < order + 1) return false;
  switch (order) {
    case 1:
      return detail::fit_fixed_order<1>(tau_s, x, n, out);
    case 2:
      return detail::fit_fixed_order<2>(tau_s, x, n, out);
    case 3:
      return detail::fit_fixed_order<3>(tau_s, x, n, out);
    case 4:
      return detail::fit_fixed_order<4>(tau_s, x, n, out);
    default:
      return false;
  }
}

// The fit evaluated at tau = 0 (times given relative to the evaluation instant).
inline bool fit_polynomial(std::uint32_t order, const double* tau_s, const double* x,
                           std::uint32_t n, PolynomialAtZero& out) {
  FittedPolynomial p;
  if (!fit_polynomial(order, tau_s, x, n, p)) return false;
  out = evaluate(p, 0.0);
  return std::isfinite(out.position) && std::isfinite(out.velocity) &&
         std::isfinite(out.acceleration);
}

}  // namespace edgestamp
