// The least-squares fit behind EdgeCalibration::learn(): x(t) through a window of events as a
// polynomial in time plus one constant per edge type. Internal to edge_calibration.cpp.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "polynomial_fit.hpp"

namespace edgestamp::edge_fit {

// Order of the learning fit. It is evaluated at the centre of the window, where the odd
// terms the fit misses cancel. Order 2 was biased by up to 0.04 counts near the ends of the
// paper's strokes, where 33 events are far from a parabola; order 4 leaves < 1e-3.
constexpr std::uint32_t kLearningOrder = 4;
constexpr int kPolynomialTerms = static_cast<int>(kLearningOrder) + 1;

// Two least-squares fits through (tau, a) and (tau, b), with one factorization of the normal
// equations: a polynomial of order kLearningOrder in time plus one constant per edge type
// other than type 0. Their polynomials' values at tau = 0 and the residual sum of squares of
// a. Times centred and scaled onto [-1, 1] as in polynomial_fit. The type constants absorb
// the duty-cycle and phase errors, which repeat on every line: what is left in the residual
// is the line-spacing error (< 0.03 counts even at the datasheet maxima) and the motion that
// the polynomial misses, so the residual measures smoothness whatever the errors' size.
struct TwoFits {
  double a_at_zero;
  double b_at_zero;
  double a_square_sum;
};

constexpr int kTerms = kPolynomialTerms + 3;  // and one constant for each type but type 0

inline bool fit_two(const double* tau_s, const double* a, const double* b, const std::uint8_t* type,
                    std::uint32_t n, std::size_t types, TwoFits& out) {
  using Vector = Eigen::Matrix<double, kTerms, 1>;
  using Matrix = Eigen::Matrix<double, kTerms, kTerms>;
  constexpr int kPowers = 2 * kPolynomialTerms - 1;
  detail::TimeScale scale{};
  if (!detail::scale_times(tau_s, n, scale)) return false;
  const double centre_s = scale.centre_s;
  const double half_span_s = scale.half_span_s;
  const double inverse_half_span = 1.0 / half_span_s;  // a multiplication per point
  // Sums instead of outer products of the 8-term rows: the polynomial block is a Hankel
  // matrix of the power sums of u; a type column (the indicator of type c minus that of
  // type 0, a zero-sum gauge, so that the polynomial keeps the mean of the types) needs the
  // power sums of u over each type's events.
  std::array<double, kPowers> power_sums{};
  std::array<std::array<double, kPolynomialTerms>, 4> type_power_sums{};  // [t][0]: count
  std::array<double, 4> type_a{};
  std::array<double, 4> type_b{};
  std::array<double, kPolynomialTerms> moments_a{};
  std::array<double, kPolynomialTerms> moments_b{};
  double a_squares = 0.0;
  for (std::uint32_t i = 0; i < n; ++i) {
    // The powers of u once, then each sum: every sum sees the same additions in the same
    // order as a loop that interleaves them, so the result is the same to the bit.
    const double u = (tau_s[i] - centre_s) * inverse_half_span;
    std::array<double, kPowers> power;
    power[0] = 1.0;
    for (std::size_t k = 1; k < power.size(); ++k) power[k] = power[k - 1] * u;
    for (std::size_t k = 0; k < power.size(); ++k) power_sums[k] += power[k];
    std::array<double, kPolynomialTerms>& type_sums = type_power_sums[type[i]];
    const double ai = a[i];
    const double bi = b[i];
    for (std::size_t k = 0; k < kPolynomialTerms; ++k) {
      type_sums[k] += power[k];
      moments_a[k] += power[k] * ai;
      moments_b[k] += power[k] * bi;
    }
    type_a[type[i]] += ai;
    type_b[type[i]] += bi;
    a_squares += ai * ai;
  }
  Vector rhs_a = Vector::Zero();
  Vector rhs_b = Vector::Zero();
  for (int k = 0; k < kPolynomialTerms; ++k) {
    rhs_a[k] = moments_a[static_cast<std::size_t>(k)];
    rhs_b[k] = moments_b[static_cast<std::size_t>(k)];
  }
  Matrix gram = Matrix::Identity();  // the type block stays 1 with one type: q = 0 there
  for (int j = 0; j < kPolynomialTerms; ++j) {
    for (int k = 0; k < kPolynomialTerms; ++k) {
      gram(j, k) = power_sums[static_cast<std::size_t>(j + k)];
    }
  }
  if (types == 4) {
    // Every type must be in the window, or its constant is not determined.
    for (const auto& sums : type_power_sums) {
      if (!(sums[0] > 0.0)) return false;
    }
    for (std::size_t c = 1; c < 4; ++c) {
      const int row = kPolynomialTerms + static_cast<int>(c) - 1;
      for (int j = 0; j < kPolynomialTerms; ++j) {
        const auto k = static_cast<std::size_t>(j);
        gram(row, j) = type_power_sums[c][k] - type_power_sums[0][k];
        gram(j, row) = gram(row, j);
      }
      for (std::size_t d = 1; d < 4; ++d) {
        gram(row, kPolynomialTerms + static_cast<int>(d) - 1) =
            type_power_sums[0][0] + (c == d ? type_power_sums[c][0] : 0.0);
      }
      rhs_a[row] = type_a[c] - type_a[0];
      rhs_b[row] = type_b[c] - type_b[0];
    }
  }
  // What is asked of the fit are three scalars, not its coefficients: with G = L D L^T (L
  // unit lower triangular), the value at tau = 0 is p^T G^-1 r = (L^-1 p)^T D^-1 (L^-1 r), p
  // the basis at tau = 0, and the residual |a - A q|^2 = a.a - r_a^T G^-1 r_a. So one
  // factorization and three forward substitutions, no back substitution, no square root.
  // Written out for the 8x8 case: Eigen's pivoting LDLT and its two solves were 240 ns of a
  // 500 ns learning here.
  Matrix l;              // strictly lower part used
  Vector pivot;          // D
  Vector inverse_pivot;  // 1 / D: a multiplication instead of a division per element
  double pivot_min = HUGE_VAL;
  double pivot_max = 0.0;
  for (int j = 0; j < kTerms; ++j) {
    std::array<double, kTerms> scaled{};  // l(j, k) d_k
    double d = gram(j, j);
    for (int k = 0; k < j; ++k) {
      scaled[static_cast<std::size_t>(k)] = l(j, k) * pivot[k];
      d -= l(j, k) * scaled[static_cast<std::size_t>(k)];
    }
    if (!(d > 0.0)) return false;  // not positive definite: rank-deficient
    pivot_min = d < pivot_min ? d : pivot_min;
    pivot_max = d > pivot_max ? d : pivot_max;
    pivot[j] = d;
    inverse_pivot[j] = 1.0 / d;
    for (int i = j + 1; i < kTerms; ++i) {
      double sum = gram(i, j);
      for (int k = 0; k < j; ++k) sum -= l(i, k) * scaled[static_cast<std::size_t>(k)];
      l(i, j) = sum * inverse_pivot[j];
    }
  }
  // The same test as polynomial_fit's on the pivots D.
  if (!(pivot_min > detail::kRankTolerance * pivot_max)) return false;
  Vector at_zero = Vector::Zero();  // the basis at tau = 0: the polynomial's powers, no type
  double power = 1.0;
  for (int j = 0; j < kPolynomialTerms; ++j) {
    at_zero[j] = power;
    power *= -centre_s * inverse_half_span;
  }
  const auto forward = [&l](Vector& v) {  // v <- L^-1 v
    for (int i = 1; i < kTerms; ++i) {
      double sum = v[i];
      for (int k = 0; k < i; ++k) sum -= l(i, k) * v[k];
      v[i] = sum;
    }
  };
  forward(at_zero);
  forward(rhs_a);
  forward(rhs_b);
  const Vector weighted = at_zero.cwiseProduct(inverse_pivot);
  out.a_at_zero = weighted.dot(rhs_a);
  out.b_at_zero = weighted.dot(rhs_b);
  const double explained = rhs_a.cwiseProduct(inverse_pivot).dot(rhs_a);
  out.a_square_sum = a_squares > explained ? a_squares - explained : 0.0;
  return std::isfinite(out.a_at_zero) && std::isfinite(out.b_at_zero);
}

}  // namespace edgestamp::edge_fit
