// A bank of Kalman filters on state [x, v, a] (counts, counts/s, counts/s^2) that differ only
// in the spectral density q of their white-jerk process noise, mixed by the interacting
// multiple model algorithm (Blom & Bar-Shalom, IEEE TAC 1988; Bar-Shalom, Li, Kirubarajan,
// "Estimation with Applications to Tracking and Navigation", 2001, sec. 11.6.6). No single q
// holds on both a fast sine (q large, or the filter lags) and a dither over two counts (q
// small, or every edge error shows in the velocity): the innovations say which q fits now.
// Fixed-size arrays, no allocation, O(models) work per step.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace edgestamp {

struct JerkModel {
  std::array<double, 3> x{};                 // position, velocity, acceleration
  std::array<std::array<double, 3>, 3> p{};  // covariance, kept symmetric
};

// Exact discretisation of the continuous white-jerk model over dt (Bar-Shalom et al. 2001,
// eq. 6.2.3-7 with one more integrator): x' = F x, P' = F P F' + Q(q, dt) with
// F = [1 dt dt^2/2; 0 1 dt; 0 0 1] and Q = q [dt^5/20 dt^4/8 dt^3/6; . dt^3/3 dt^2/2; . . dt].
// Two predictions over dt1 and dt2 equal one over dt1 + dt2, so the filter may stop at any
// instant (a sample) without changing what it predicts for the next edge.
inline void predict(JerkModel& m, double q, double dt) noexcept {
  const double h = 0.5 * dt * dt;
  m.x[0] += dt * m.x[1] + h * m.x[2];
  m.x[1] += dt * m.x[2];
  std::array<std::array<double, 3>, 3> fp{};  // F P
  for (std::size_t j = 0; j < 3; ++j) {
    fp[0][j] = m.p[0][j] + dt * m.p[1][j] + h * m.p[2][j];
    fp[1][j] = m.p[1][j] + dt * m.p[2][j];
    fp[2][j] = m.p[2][j];
  }
  for (std::size_t i = 0; i < 3; ++i) {  // (F P) F'
    m.p[i][0] = fp[i][0] + dt * fp[i][1] + h * fp[i][2];
    m.p[i][1] = fp[i][1] + dt * fp[i][2];
    m.p[i][2] = fp[i][2];
  }
  const double dt2 = dt * dt;
  const double dt3 = dt2 * dt;
  m.p[0][0] += q * dt3 * dt2 / 20.0;
  m.p[0][1] += q * dt2 * dt2 / 8.0;
  m.p[0][2] += q * dt3 / 6.0;
  m.p[1][1] += q * dt3 / 3.0;
  m.p[1][2] += q * dt2 / 2.0;
  m.p[2][2] += q * dt;
  m.p[1][0] = m.p[0][1];  // symmetric by construction, not by rounding
  m.p[2][0] = m.p[0][2];
  m.p[2][1] = m.p[1][2];
}

struct Innovation {
  double residual;  // z - predicted position
  double variance;  // S = P00 + r
};

// Position measurement z with variance r (H = [1 0 0]). Joseph form
// P' = (I - K H) P (I - K H)' + K r K' (Bucy & Joseph 1968): stays symmetric positive
// semi-definite through the rounding that the short form P - K S K' can turn indefinite
// when r is tiny next to P00 (a calibrated edge after a long gap).
inline Innovation update(JerkModel& m, double z, double r) noexcept {
  const double s = m.p[0][0] + r;
  const double y = z - m.x[0];
  const std::array<double, 3> k{m.p[0][0] / s, m.p[1][0] / s, m.p[2][0] / s};
  for (std::size_t i = 0; i < 3; ++i) m.x[i] += k[i] * y;
  const std::array<double, 3> p0{m.p[0][0], m.p[0][1], m.p[0][2]};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = i; j < 3; ++j) {
      m.p[i][j] += -k[i] * p0[j] - p0[i] * k[j] + k[i] * k[j] * (p0[0] + r);
      m.p[j][i] = m.p[i][j];
    }
  }
  return {y, s};
}

class JerkFilterBank {
 public:
  static constexpr std::size_t kMaxModels = 12;

  // q levels geometric from q_min to q_max; `switch_s` is the mean time the motion keeps one
  // jerk level (the Markov chain's sojourn time, so the switching does not depend on how
  // often edges come).
  void configure(double q_min, double q_max, std::uint32_t models, double switch_s) noexcept {
    count_ = models < 1 ? 1 : (models > kMaxModels ? kMaxModels : models);
    for (std::size_t i = 0; i < count_; ++i) {
      const double f = count_ > 1 ? static_cast<double>(i) / static_cast<double>(count_ - 1) : 0.0;
      q_[i] = q_min * std::pow(q_max / q_min, f);
    }
    switch_s_ = switch_s;
  }

  void start(double x, double var_x, double var_v, double var_a) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      models_[i] = JerkModel{};
      models_[i].x[0] = x;
      models_[i].p[0][0] = var_x;
      models_[i].p[1][1] = var_v;
      models_[i].p[2][2] = var_a;
      mu_[i] = 1.0 / static_cast<double>(count_);
      quadratic_[i] = 0.0;
      log_variance_[i] = 0.0;
      variance_product_[i] = 1.0;
    }
    pending_ = false;
  }

  // Predicts every model over dt, after the IMM interaction when `interact` (once per
  // controller sample: mixing per event cost a full FIFO 3x the time for the same chain).
  void advance(double dt, bool interact = true) noexcept {
    if (interact && count_ > 1 && dt > 0.0) mix(1.0 - std::exp(-dt / switch_s_));
    for (std::size_t i = 0; i < count_; ++i) predict(models_[i], q_[i], dt);
  }

  // One edge: every model updated with z, r, and its innovation likelihood N(y; 0, S) kept
  // for commit(). Returns the measurement variance the innovations show,
  // sum mu_i (y_i^2 - (S_i - r)) (covariance matching: E[y^2] = P00 + r), for the caller's
  // running estimate of r.
  double measure(double z, double r) noexcept {
    double shown = 0.0;
    for (std::size_t i = 0; i < count_; ++i) {
      const Innovation in = update(models_[i], z, r);
      quadratic_[i] += in.residual * in.residual / in.variance;
      // The product of the S, its log taken only when it leaves [1e-100, 1e100]: one log per
      // model per event was a third of a full FIFO's update.
      variance_product_[i] *= in.variance;
      if (!(variance_product_[i] > 1e-100 && variance_product_[i] < 1e100)) fold_log(i);
      shown += mu_[i] * (in.residual * in.residual - (in.variance - r));
    }
    pending_ = true;
    return shown;
  }

  // The mode probabilities from the likelihoods of the edges measured since the last commit
  // (their product: the models ran independently between two interactions).
  void commit() noexcept {
    if (!pending_) return;
    pending_ = false;
    std::array<double, kMaxModels> log_l{};
    double best = -HUGE_VAL;
    for (std::size_t i = 0; i < count_; ++i) {
      fold_log(i);
      log_l[i] = -0.5 * (quadratic_[i] + log_variance_[i]);
      if (log_l[i] > best) best = log_l[i];
      quadratic_[i] = 0.0;
      log_variance_[i] = 0.0;
    }
    double sum = 0.0;
    std::array<double, kMaxModels> w{};
    for (std::size_t i = 0; i < count_; ++i) {
      w[i] = mu_[i] * std::exp(log_l[i] - best);
      sum += w[i];
    }
    if (sum > 0.0 && std::isfinite(sum)) {  // else keep the prior probabilities
      for (std::size_t i = 0; i < count_; ++i) mu_[i] = std::max(w[i] / sum, kMinProbability);
    }
  }

  // The counter's interval [low, high] as what it is, an inequality: each model's Gaussian
  // truncated to it and moment-matched (Simon & Simon, "Constrained Kalman filtering via
  // density function truncation", IET Control Theory Appl. 2010). The bounds are edges, known
  // to variance r: the truncated variable is x - bound, of variance P00 + r. A pseudo-
  // measurement at the bound instead reads "at most here" as "here", and at a high q, sample
  // after sample without an edge, it drove the velocity through zero (a limit cycle at -2.3x
  // the true velocity on a slow constant velocity). Mode probabilities unchanged. Returns
  // whether any model's mean was outside.
  bool constrain(double low, double high, double r) noexcept {
    bool any = false;
    for (std::size_t i = 0; i < count_; ++i) {
      JerkModel& m = models_[i];
      any = any || m.x[0] < low || m.x[0] > high;
      truncate(m, high, r, +1.0);
      truncate(m, low, r, -1.0);
    }
    return any;
  }

  // Whether the interval binds any model: a mean within `sigmas` standard deviations of a
  // bound or beyond it.
  static bool near_bounds(const JerkModel& m, double low, double high, double r,
                          double sigmas) noexcept {
    const double sd = std::sqrt(m.p[0][0] + r);
    return m.x[0] > high - sigmas * sd || m.x[0] < low + sigmas * sd;
  }

  // The IMM's combined estimate, sum mu_i x_i, of the bank or of `at` (the bank's models
  // predicted elsewhere).
  std::array<double, 3> combined() const noexcept { return combined(models_); }
  std::array<double, 3> combined(const std::array<JerkModel, kMaxModels>& at) const noexcept {
    std::array<double, 3> x{};
    double sum = 0.0;
    for (std::size_t i = 0; i < count_; ++i) sum += mu_[i];
    for (std::size_t i = 0; i < count_; ++i) {
      for (std::size_t k = 0; k < 3; ++k) x[k] += mu_[i] / sum * at[i].x[k];
    }
    return x;
  }

  // Clamps every model's velocity to +-v_max and acceleration to +-a_max (a standstill
  // bound, estimate_guard.hpp); the covariance is left as it is.
  void limit(double v_max, double a_max) noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      models_[i].x[1] = std::clamp(models_[i].x[1], -v_max, v_max);
      models_[i].x[2] = std::clamp(models_[i].x[2], -a_max, a_max);
    }
  }

  // Moves the origin of positions by dx counts (re-basing on a new reference edge).
  void shift(double dx) noexcept {
    for (std::size_t i = 0; i < count_; ++i) models_[i].x[0] -= dx;
  }

  bool finite() const noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      for (std::size_t k = 0; k < 3; ++k) {
        if (!std::isfinite(models_[i].x[k]) || !std::isfinite(models_[i].p[k][k])) return false;
      }
    }
    return true;
  }

  std::size_t size() const noexcept { return count_; }
  double q(std::size_t i) const noexcept { return q_[i]; }
  double probability(std::size_t i) const noexcept { return mu_[i]; }
  const std::array<JerkModel, kMaxModels>& models() const noexcept { return models_; }

 private:
  // So that a model the data ruled out for a while can come back within a few edges.
  static constexpr double kMinProbability = 1e-6;

  // Truncates model m to side * (x - bound) <= 0 (side +1: x <= bound, -1: x >= bound).
  // With a = side * (bound - mean) / sd and lambda = phi(a) / Phi(a), the truncated normal
  // has mean mean - side sd lambda and variance sd^2 (1 - a lambda - lambda^2) (Johnson,
  // Kotz & Balakrishnan, Continuous Univariate Distributions, eq. 13.134); the rest of the
  // state follows through the regression on x, gain P(:,0) / (P00 + r).
  static void truncate(JerkModel& m, double bound, double r, double side) noexcept {
    const double s = m.p[0][0] + r;
    if (!(s > 0.0)) return;
    const double sd = std::sqrt(s);
    const double a = side * (bound - m.x[0]) / sd;
    // Only a mean beyond the bound is corrected. Inside, the nearer bound is mostly the edge
    // just measured, whose error the measurement already carries: truncating again at every
    // sample counted it twice, and at a high q pushed the velocity into a limit cycle.
    if (a >= 0.0) return;
    constexpr double kInvSqrt2 = 0.70710678118654752;
    constexpr double kInvSqrt2Pi = 0.39894228040143268;
    const double cdf = 0.5 * std::erfc(-a * kInvSqrt2);
    // phi / Phi, by its asymptote -a + 1/(-a) far below the mean where Phi underflows.
    const double lambda = cdf > 1e-300 ? kInvSqrt2Pi * std::exp(-0.5 * a * a) / cdf : -a - 1.0 / a;
    const double shrink = std::clamp(a * lambda + lambda * lambda, 0.0, 1.0);  // 1 - var_t/var
    const std::array<double, 3> k{m.p[0][0] / s, m.p[1][0] / s, m.p[2][0] / s};
    for (std::size_t i = 0; i < 3; ++i) m.x[i] -= k[i] * side * sd * lambda;
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t j = 0; j < 3; ++j) m.p[i][j] -= k[i] * k[j] * s * shrink;
    }
  }

  // IMM interaction with a chain that moves only to the neighbouring q level, with
  // probability `leave` over the step (split between both neighbours inside the bank).
  void mix(double leave) noexcept {
    std::array<JerkModel, kMaxModels> mixed{};
    std::array<double, kMaxModels> c{};
    for (std::size_t j = 0; j < count_; ++j) {
      std::array<double, 3> w{};  // from j-1, j, j+1
      double cj = 0.0;
      for (std::size_t s = 0; s < 3; ++s) {
        if ((s == 0 && j == 0) || (s == 2 && j + 1 == count_)) continue;
        const std::size_t i = j + s - 1;
        const double from_i = (i == 0 || i + 1 == count_) ? leave : 0.5 * leave;
        w[s] = (i == j ? 1.0 - leave : from_i) * mu_[i];
        cj += w[s];
      }
      c[j] = cj;
      if (!(cj > 0.0)) {
        mixed[j] = models_[j];
        continue;
      }
      JerkModel& m = mixed[j];
      for (std::size_t s = 0; s < 3; ++s) {
        if (w[s] == 0.0) continue;
        const JerkModel& src = models_[j + s - 1];
        for (std::size_t k = 0; k < 3; ++k) m.x[k] += w[s] / cj * src.x[k];
      }
      for (std::size_t s = 0; s < 3; ++s) {
        if (w[s] == 0.0) continue;
        const JerkModel& src = models_[j + s - 1];
        std::array<double, 3> d{};
        for (std::size_t k = 0; k < 3; ++k) d[k] = src.x[k] - m.x[k];
        for (std::size_t a = 0; a < 3; ++a) {
          for (std::size_t b = 0; b < 3; ++b) m.p[a][b] += w[s] / cj * (src.p[a][b] + d[a] * d[b]);
        }
      }
    }
    models_ = mixed;
    mu_ = c;
  }

  void fold_log(std::size_t i) noexcept {
    log_variance_[i] += std::log(variance_product_[i]);
    variance_product_[i] = 1.0;
  }

  std::size_t count_ = 1;
  // Likelihood terms of the edges since the last commit: sum y^2 / S, and log prod S as a
  // folded log and a running product.
  std::array<double, kMaxModels> quadratic_{};
  std::array<double, kMaxModels> log_variance_{};
  std::array<double, kMaxModels> variance_product_{};
  bool pending_ = false;
  std::array<double, kMaxModels> q_{};
  std::array<double, kMaxModels> mu_{};
  std::array<JerkModel, kMaxModels> models_{};
  double switch_s_ = 0.05;
};

}  // namespace edgestamp
