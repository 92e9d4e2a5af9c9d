// The fitted polynomial of time stamping in ticks, and its solve from power sums (issue 18):
// the Hankel normal equations of sliding_fit.hpp, with an estimate of their condition number
// that decides when polynomial_fit.hpp fits a window instead.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "edgestamp/estimator.hpp"
#include "polynomial_fit.hpp"

namespace edgestamp {

// p(dt) = sum_j q[j] u^j, u = (dt - centre_ticks) * inv_half_ticks, dt in ticks since K's
// newest event; positions in counts relative to its edge.
struct TickPolynomial {
  std::uint32_t order = 0;
  double centre_ticks = 0.0;
  double inv_half_ticks = 1.0;
  double per_second = 1.0;  // clock_hz * inv_half_ticks: du/dt in 1/s
  std::array<double, kMaxFitOrder + 1> q{};

  // Position, velocity [counts/s] and acceleration [counts/s^2] at dt ticks.
  PolynomialAtZero at(double dt_ticks) const noexcept {
    const double u0 = (dt_ticks - centre_ticks) * inv_half_ticks;
    if (order == 2) {  // the loop below, unrolled: the same operations but on exact zeros
      const double inner = q[2] * u0 + q[1];
      return {inner * u0 + q[0], (q[2] * u0 + inner) * per_second,
              2.0 * q[2] * (per_second * per_second)};
    }
    double value = 0.0;
    double slope = 0.0;
    double curvature = 0.0;
    for (std::uint32_t j = order + 1; j-- > 0;) {
      curvature = curvature * u0 + 2.0 * slope;
      slope = slope * u0 + value;
      value = value * u0 + q[j];
    }
    return {value, slope * per_second, curvature * (per_second * per_second)};
  }
};

namespace detail {

// q of order Order from the power sums s[0..2 Order] and moments r[0..Order]: LDL^T of the
// Hankel matrix without pivoting (its first pivot S_0 = n is the largest diagonal element on
// [-1, 1]), refused as polynomial_fit.hpp refuses it: a pivot not above kRankTolerance times
// the largest, or a result that is not finite.
template <std::size_t Order>
bool solve_power_sums(const double* s, const double* r, double* q, double& condition) noexcept {
  condition = 0.0;
  constexpr std::size_t N = Order + 1;
  double l[N][N];
  double d[N];
  double inv_d[N];
  for (std::size_t j = 0; j < N; ++j) {
    double dj = s[2 * j];
    for (std::size_t k = 0; k < j; ++k) dj -= l[j][k] * l[j][k] * d[k];
    if (!(dj > 0.0)) return false;
    d[j] = dj;
    inv_d[j] = 1.0 / dj;
    for (std::size_t i = j + 1; i < N; ++i) {
      double v = s[i + j];
      for (std::size_t k = 0; k < j; ++k) v -= l[i][k] * l[j][k] * d[k];
      l[i][j] = v * inv_d[j];
    }
  }
  double d_min = d[0];
  double d_max = d[0];
  for (std::size_t j = 1; j < N; ++j) {
    d_min = d[j] < d_min ? d[j] : d_min;
    d_max = d[j] > d_max ? d[j] : d_max;
  }
  if (!(d_min > kRankTolerance * d_max)) return false;
  // The condition number of the Hankel matrix G, within a factor N^2 above:
  // trace(G) trace(G^-1), with G^-1 = L^-T D^-1 L^-1 (L^-1 unit lower triangular).
  double inv_l[N][N];
  double trace = 0.0;
  double inv_trace = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    trace += s[2 * i];
    inv_l[i][i] = 1.0;
    double row = 1.0;
    for (std::size_t j = 0; j < i; ++j) {
      double v = 0.0;
      for (std::size_t k = j; k < i; ++k) v -= l[i][k] * inv_l[k][j];
      inv_l[i][j] = v;
      row += v * v;
    }
    inv_trace += row * inv_d[i];
  }
  condition = trace * inv_trace;
  double y[N];
  for (std::size_t i = 0; i < N; ++i) {
    double v = r[i];
    for (std::size_t k = 0; k < i; ++k) v -= l[i][k] * y[k];
    y[i] = v;
  }
  bool finite = true;
  for (std::size_t i = N; i-- > 0;) {
    double v = y[i] * inv_d[i];
    for (std::size_t k = i + 1; k < N; ++k) v -= l[k][i] * q[k];
    q[i] = v;
    finite = finite && std::isfinite(v);
  }
  return finite;
}

// Orders 1 and 2 in closed form (the adjugate over the determinant: one division, where the
// LDL^T chain has three in a row), with the same condition estimate, trace(G) trace(G^-1).
template <>
inline bool solve_power_sums<1>(const double* s, const double* r, double* q,
                                double& condition) noexcept {
  condition = 0.0;
  const double det = s[0] * s[2] - s[1] * s[1];
  if (!(det > 0.0)) return false;
  const double inv_det = 1.0 / det;
  const double trace = s[0] + s[2];
  condition = trace * trace * inv_det;
  q[0] = (s[2] * r[0] - s[1] * r[1]) * inv_det;
  q[1] = (s[0] * r[1] - s[1] * r[0]) * inv_det;
  return std::isfinite(q[0]) && std::isfinite(q[1]);
}

template <>
inline bool solve_power_sums<2>(const double* s, const double* r, double* q,
                                double& condition) noexcept {
  condition = 0.0;
  const double a00 = s[2] * s[4] - s[3] * s[3];
  const double a01 = s[2] * s[3] - s[1] * s[4];
  const double a02 = s[1] * s[3] - s[2] * s[2];
  const double a11 = s[0] * s[4] - s[2] * s[2];
  const double a12 = s[1] * s[2] - s[0] * s[3];
  const double a22 = s[0] * s[2] - s[1] * s[1];
  const double det = s[0] * a00 + s[1] * a01 + s[2] * a02;
  if (!(det > 0.0)) return false;
  const double inv_det = 1.0 / det;
  condition = (s[0] + s[2] + s[4]) * (a00 + a11 + a22) * inv_det;
  q[0] = (a00 * r[0] + a01 * r[1] + a02 * r[2]) * inv_det;
  q[1] = (a01 * r[0] + a11 * r[1] + a12 * r[2]) * inv_det;
  q[2] = (a02 * r[0] + a12 * r[1] + a22 * r[2]) * inv_det;
  return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
}

// C(k, j) for k <= 2 kMaxFitOrder.
inline constexpr std::array<std::array<double, 2 * kMaxFitOrder + 1>, 2 * kMaxFitOrder + 1>
    kBinomial = [] {
      std::array<std::array<double, 2 * kMaxFitOrder + 1>, 2 * kMaxFitOrder + 1> c{};
      for (std::size_t k = 0; k < c.size(); ++k) {
        c[k][0] = 1.0;
        for (std::size_t j = 1; j <= k; ++j)
          c[k][j] = c[k - 1][j - 1] + (j < k ? c[k - 1][j] : 0.0);
      }
      return c;
    }();

}  // namespace detail

}  // namespace edgestamp
