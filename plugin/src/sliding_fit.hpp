// Time stamping's least-squares fit (eq. (4) of Merry et al.) from the power sums of its
// centred time, kept across refits when K slides by a few events (issue 18).
//
// The normal equations of a polynomial of order m in u are a Hankel matrix of the power sums
// S_k = sum u_i^k (k <= 2m) and the moments R_k = sum u_i^k x_i (k <= m): 2m + 1 + m + 1
// numbers, against (m + 1)^2 for the outer products that polynomial_fit.hpp accumulates. When K
// changes by adding one event and removing another (FitWindow's journal), the sums change by
// two events' powers, whatever n. They are kept in the time frame of the last full
// accumulation (origin t0, centre c0, half-span h0: the window then, u in [-1, 1]) and moved
// onto the current window's own centred frame, the one polynomial_fit.hpp solves in, by the
// binomial transform, so the solve sees the same well-conditioned matrix. Re-accumulated from
// scratch (rebuild) when the frame has moved by more than kMaxShift of its half-span or its
// span changed by more than kMaxScale (the transform would then amplify rounding), every
// kMaxSlides slides (rounding of the removals), and whenever FitWindow's journal is incomplete
// (a reset, a lost event, more than a few events since the last fit). Poorly conditioned
// windows are left to polynomial_fit.hpp (power_sums.hpp). tests/plugin/test_sliding_fit.cpp
// holds the result to polynomial_fit.hpp's within 1e-12 of the window's positions.
//
// The polynomial is kept in ticks since K's newest event, with the reciprocals the evaluation
// needs, so that a sample without a new event costs a Horner evaluation and no division.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "edgestamp/estimator.hpp"
#include "edgestamp/internal/skip_event_window.hpp"
#include "estimate_guard.hpp"
#include "polynomial_fit.hpp"
#include "power_sums.hpp"

namespace edgestamp {

class SlidingFit {
 public:
  // Rebuild at least this often: each removal leaves the rounding of its addition behind.
  static constexpr std::uint32_t kMaxSlides = 32;
  // The frame may move by this many of its half-spans, and its half-span change by this
  // factor, before the sums are re-accumulated in the window's own frame.
  static constexpr double kMaxShift = 0.25;
  static constexpr double kMaxScale = 1.5;

  // Orders up to max_order (1..kMaxFitOrder) are solved from the sums.
  void configure(std::uint32_t max_order) noexcept {
    terms_ = 2 * max_order + 1;
    moments_ = max_order + 1;
    invalidate();
  }
  void invalidate() noexcept { valid_ = false; }
  bool valid() const noexcept { return valid_; }

  // Full accumulation over K's n events: dt_ticks[i] their times in ticks since K's newest
  // event (newest_ticks), x_counts[i] their positions relative to its edge (newest_edge),
  // oldest last. The frame is K's own: t0 = newest_ticks, u in [-1, 1]. False when all times
  // are equal (nothing to fit through).
  bool rebuild(const double* dt_ticks, const double* x_counts, std::uint32_t n,
               std::int64_t newest_ticks, std::int64_t newest_edge) noexcept {
    valid_ = false;
    if (n == 0) return false;
    double dt_min = dt_ticks[0];
    double dt_max = dt_ticks[0];
    for (std::uint32_t i = 1; i < n; ++i) {
      dt_min = dt_ticks[i] < dt_min ? dt_ticks[i] : dt_min;
      dt_max = dt_ticks[i] > dt_max ? dt_ticks[i] : dt_max;
    }
    const double half = 0.5 * (dt_max - dt_min);
    if (!(half > 0.0)) return false;
    t0_ = newest_ticks;
    e0_ = newest_edge;
    c0_ = 0.5 * (dt_min + dt_max);
    inv_h0_ = 1.0 / half;
    integer_sums_ = false;  // positions need not be whole counts: never slid
    s_.fill(0.0);
    r_.fill(0.0);
    switch (moments_) {
      case 2:
        accumulate<1>(dt_ticks, x_counts, n);
        break;
      case 3:
        accumulate<2>(dt_ticks, x_counts, n);
        break;
      case 4:
        accumulate<3>(dt_ticks, x_counts, n);
        break;
      default:
        accumulate<4>(dt_ticks, x_counts, n);
        break;
    }
    count_ = n;
    slides_ = 0;
    valid_ = true;
    return true;
  }

  // The same for an event set of uncorrected edges (K[0] the newest, K[n-1] the oldest), in
  // the frame of its end points: K's own for the time-ordered sets of time stamping (and a
  // valid if less well conditioned one for any other order, which solve() then judges).
  template <typename EventSet>
  bool rebuild(const EventSet& k_set, std::uint32_t n) noexcept {
    valid_ = false;
    if (n == 0) return false;
    const EdgeEvent newest = k_set[0];
    const double dt_old = static_cast<double>(wrapping_sub(k_set[n - 1].ticks, newest.ticks));
    const double half = -0.5 * dt_old;
    if (!(half > 0.0)) return false;
    t0_ = newest.ticks;
    e0_ = newest.edge;
    c0_ = 0.5 * dt_old;
    inv_h0_ = 1.0 / half;
    integer_sums_ = true;
    sum_x_ = 0;
    sum_x2_ = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::int64_t x = wrapping_sub(k_set[i].edge, e0_);
      // Beyond the bound the squares could overflow: such a set is never slid.
      if (x > kMaxSlidEdge || x < -kMaxSlidEdge) integer_sums_ = false;
      if (!integer_sums_) continue;
      sum_x_ += x;
      sum_x2_ += x * x;
    }
    switch (moments_) {
      case 2:
        accumulate_events<1>(k_set, n);
        break;
      case 3:
        accumulate_events<2>(k_set, n);
        break;
      case 4:
        accumulate_events<3>(k_set, n);
        break;
      default:
        accumulate_events<4>(k_set, n);
        break;
    }
    count_ = n;
    slides_ = 0;
    valid_ = true;
    return true;
  }

  // Slides the sums along the journal of `window` (a FitWindow) and clears it. True when they
  // now hold its K of `size` events; false when they must be rebuilt from it: they did not
  // hold its K as of the last clear, the journal is incomplete, or a rebuild is due.
  template <typename Window>
  bool follow(Window& window, std::uint32_t size) noexcept {
    bool slid = valid_ && window.journal_complete();
    for (std::uint32_t i = 0; slid && i < window.journal_size(); ++i)
      slid = slide(window.journal(i));
    window.clear_journal();
    return slid && count_ == size;
  }

  // K changed by `change` (FitWindow's journal): its added event's powers added to the sums,
  // its removed one's subtracted, computed from their ticks and edges exactly as when they
  // were added. False (and invalid: rebuild) when the sums are due for a rebuild.
  template <typename Change>
  bool slide(const Change& change) noexcept {
    if (!valid_ || !integer_sums_ || slides_ >= kMaxSlides) return valid_ = false;
    const std::int64_t added = wrapping_sub(change.added.edge, e0_);
    if (added > kMaxSlidEdge || added < -kMaxSlidEdge) return valid_ = false;
    add_term(u_of(change.added.ticks), static_cast<double>(added), 1.0);
    sum_x_ += added;
    sum_x2_ += added * added;
    ++count_;
    if (change.removes) {
      const std::int64_t removed = wrapping_sub(change.removed.edge, e0_);
      add_term(u_of(change.removed.ticks), static_cast<double>(removed), -1.0);
      sum_x_ -= removed;
      sum_x2_ -= removed * removed;
      --count_;
    }
    ++slides_;
    return true;
  }

  enum class Solved {
    kYes,
    // The window is too poorly conditioned for the sums to agree with polynomial_fit.hpp
    // within 1e-12 (its normal equations' condition number above kMaxCondition), or the sums refuse
    // it: fit it with polynomial_fit.hpp, which also decides whether it is determined.
    kUseReference,
    kDrifted,  // the frame moved too far from the sums' (now invalid): rebuild, solve again
  };
  // Two different roundings of a fit differ by up to its normal equations' condition number
  // times 1e-16 of the window's positions. Above these (per order; estimated within N^2,
  // see solve_power_sums), by more than 1e-12 happened (tests/plugin/test_sliding_fit.cpp).
  // Evenly spread events: 4.5-5.3 (m = 1), 20-25, 106-122, 565-1090 (m = 4), n = 5..64:
  // order 4 is always left to polynomial_fit.hpp (limit 0), order 3 and below only when the
  // events are unevenly spread (clusters, a stall or a burst inside the window).
  static constexpr std::array<double, kMaxFitOrder + 1> kMaxCondition{0.0, 1e3, 100.0, 200.0, 0.0};

  // The fit of order `order` (<= max_order) through the count_ events the sums hold, whose
  // newest is `newest` and oldest `oldest`, in their own centred frame as polynomial_fit.hpp
  // solves it.
  Solved solve(std::uint32_t order, const EdgeEvent& newest, const EdgeEvent& oldest,
               double clock_hz, TickPolynomial& out) noexcept {
    const double dt_old = static_cast<double>(wrapping_sub(oldest.ticks, newest.ticks));
    const double half = -0.5 * dt_old;
    if (!(half > 0.0)) return Solved::kUseReference;
    std::array<double, 2 * kMaxFitOrder + 1> moved_s;
    std::array<double, kMaxFitOrder + 1> moved_r;
    const double* s = s_.data();  // the sums are in K's own frame after a rebuild
    const double* r = r_.data();
    double centre_ticks = c0_;
    double inv_half_ticks = inv_h0_;
    if (slides_ > 0) {
      if (!transform(newest, dt_old, half, moved_s, moved_r)) {
        valid_ = false;
        return Solved::kDrifted;
      }
      s = moved_s.data();
      r = moved_r.data();
      centre_ticks = 0.5 * dt_old;
      inv_half_ticks = 1.0 / half;
    }
    bool solved = false;
    double condition = 0.0;
    switch (order) {
      case 1:
        solved = detail::solve_power_sums<1>(s, r, out.q.data(), condition);
        break;
      case 2:
        solved = detail::solve_power_sums<2>(s, r, out.q.data(), condition);
        break;
      case 3:
        solved = detail::solve_power_sums<3>(s, r, out.q.data(), condition);
        break;
      case 4:
        solved = detail::solve_power_sums<4>(s, r, out.q.data(), condition);
        break;
      default:
        break;
    }
    if (!solved || !(condition <= kMaxCondition[order])) return Solved::kUseReference;
    if (slides_ > 0 && all_at(wrapping_sub(newest.edge, e0_))) {
      // Every event on the newest one's edge (a standstill or vibration on one edge, a skip
      // that returns to it): the fit is exactly 0 there, as polynomial_fit.hpp finds it,
      // not the rounding the transform leaves, which would flip the count-interval clamp.
      for (std::uint32_t j = 0; j <= order; ++j) out.q[j] = 0.0;
    }
    out.order = order;
    out.centre_ticks = centre_ticks;
    out.inv_half_ticks = inv_half_ticks;
    out.per_second = clock_hz * inv_half_ticks;
    return Solved::kYes;
  }

  std::uint32_t count() const noexcept { return count_; }
  std::uint32_t slides() const noexcept { return slides_; }

 private:
  // Every event the sums hold has x == dx (whole counts): sum (x - dx)^2 == 0, exactly.
  bool all_at(std::int64_t dx) const noexcept {
    const auto n = static_cast<std::int64_t>(count_);
    if (!integer_sums_ || dx > kMaxSlidEdge || dx < -kMaxSlidEdge) return false;
    return sum_x_ == n * dx && sum_x2_ == n * dx * dx;
  }
  double u_of(std::int64_t ticks) const noexcept {
    return (static_cast<double>(wrapping_sub(ticks, t0_)) - c0_) * inv_h0_;
  }
  double x_of(std::int64_t edge) const noexcept {
    return static_cast<double>(wrapping_sub(edge, e0_));
  }
  void add_term(double u, double x, double sign) noexcept {
    switch (moments_) {
      case 2:
        add_term<1>(u, x, sign);
        break;
      case 3:
        add_term<2>(u, x, sign);
        break;
      case 4:
        add_term<3>(u, x, sign);
        break;
      default:
        add_term<4>(u, x, sign);
        break;
    }
  }
  template <std::uint32_t Order, typename EventSet>
  void accumulate_events(const EventSet& k_set, std::uint32_t n) noexcept {
    s_.fill(0.0);
    r_.fill(0.0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const EdgeEvent event = k_set[i];
      add_term<Order>(u_of(event.ticks), x_of(event.edge), 1.0);
    }
  }
  template <std::uint32_t Order>
  void accumulate(const double* dt_ticks, const double* x_counts, std::uint32_t n) noexcept {
    for (std::uint32_t i = 0; i < n; ++i) {
      add_term<Order>((dt_ticks[i] - c0_) * inv_h0_, x_counts[i], 1.0);
    }
  }
  template <std::uint32_t Order>
  void add_term(double u, double x, double sign) noexcept {
    double power = sign;
    for (std::uint32_t k = 0; k <= 2 * Order; ++k) {
      s_[k] += power;
      if (k <= Order) r_[k] += power * x;
      power *= u;
    }
  }

  // The sums about the current window's centre, in units of its half-span, with positions
  // relative to its newest edge: u' = (u - a) / b, S'_k = b^-k sum_j C(k, j) (-a)^(k-j) S_j.
  bool transform(const EdgeEvent& newest, double dt_old, double half,
                 std::array<double, 2 * kMaxFitOrder + 1>& s,
                 std::array<double, kMaxFitOrder + 1>& r) const noexcept {
    const double centre = static_cast<double>(wrapping_sub(newest.ticks, t0_)) + 0.5 * dt_old;
    const double a = (centre - c0_) * inv_h0_;
    const double b = half * inv_h0_;
    if (!(std::fabs(a) <= kMaxShift) || !(b <= kMaxScale) || !(b * kMaxScale >= 1.0)) {
      return false;
    }
    const double inv_b = 1.0 / b;
    std::array<double, 2 * kMaxFitOrder + 1> minus_a_power;
    minus_a_power[0] = 1.0;
    for (std::uint32_t k = 1; k < terms_; ++k) minus_a_power[k] = minus_a_power[k - 1] * -a;
    double scale = 1.0;
    for (std::uint32_t k = 0; k < terms_; ++k) {
      double sk = 0.0;
      double rk = 0.0;
      for (std::uint32_t j = 0; j <= k; ++j) {
        const double c = detail::kBinomial[k][j] * minus_a_power[k - j];
        sk += c * s_[j];
        if (k < moments_) rk += c * r_[j];
      }
      s[k] = sk * scale;
      if (k < moments_) r[k] = rk * scale;
      scale *= inv_b;
    }
    const double dx = static_cast<double>(wrapping_sub(newest.edge, e0_));
    for (std::uint32_t k = 0; k < moments_; ++k) r[k] -= dx * s[k];
    return true;
  }

  std::array<double, 2 * kMaxFitOrder + 1> s_{};
  std::array<double, kMaxFitOrder + 1> r_{};
  std::int64_t t0_ = 0;
  std::int64_t e0_ = 0;
  double c0_ = 0.0;
  double inv_h0_ = 1.0;
  std::uint32_t terms_ = 5;
  std::uint32_t moments_ = 3;
  // Positions relative to e0 as whole counts, for all_at(): exact in int64 up to this.
  static constexpr std::int64_t kMaxSlidEdge = std::int64_t{1} << 20;
  bool integer_sums_ = false;
  std::int64_t sum_x_ = 0;
  std::int64_t sum_x2_ = 0;
  std::uint32_t count_ = 0;
  std::uint32_t slides_ = 0;
  bool valid_ = false;
};

}  // namespace edgestamp
