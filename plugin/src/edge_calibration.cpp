#include "edge_calibration.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "parameters.hpp"
#include "polynomial_fit.hpp"

namespace edgestamp {

namespace {

constexpr const char* kFileHeader = "edgestamp-edge-calibration 1";
// Order of the learning fit. It is evaluated at the centre of the window, where the odd
// terms the fit misses cancel. Order 2 was biased by up to 0.04 counts near the ends of the
// paper's strokes, where 33 events are far from a parabola; order 4 leaves < 1e-3.
constexpr std::uint32_t kLearningOrder = 4;
// A fit this poor (RMS residual, counts) is not a smooth motion: an impact, a velocity step
// or a wrong counts_per_rev. The encoder errors themselves are a few hundredths of a count.
constexpr double kMaxResidualRmsCounts = 0.2;
// An edge can be off by less than half a count, or its neighbours would swap; a table entry
// (the mean-free offset) by less than one.
constexpr double kMaxOffsetCounts = 0.5;
constexpr double kMaxTableOffsetCounts = 1.0;

// Two least-squares polynomials of order kLearningOrder through (tau, a) and (tau, b), with
// one factorization of the normal equations (eq. (4)): their values at tau = 0 and the
// residual sum of squares of a. Times centred and scaled onto [-1, 1] as in polynomial_fit.
struct TwoFits {
  double a_at_zero;
  double b_at_zero;
  double a_square_sum;
};

bool fit_two(const double* tau_s, const double* a, const double* b, std::uint32_t n, TwoFits& out) {
  constexpr int kTerms = static_cast<int>(kLearningOrder) + 1;
  using Vector = Eigen::Matrix<double, kTerms, 1>;
  using Matrix = Eigen::Matrix<double, kTerms, kTerms>;
  double tau_min = tau_s[0];
  double tau_max = tau_s[0];
  for (std::uint32_t i = 1; i < n; ++i) {
    tau_min = std::fmin(tau_min, tau_s[i]);
    tau_max = std::fmax(tau_max, tau_s[i]);
  }
  const double centre_s = 0.5 * (tau_min + tau_max);
  const double half_span_s = 0.5 * (tau_max - tau_min);
  if (!(half_span_s > 0.0)) return false;
  // The Gram matrix of monomials is a Hankel matrix of the power sums of u.
  std::array<double, 2 * kTerms - 1> power_sums{};
  Vector rhs_a = Vector::Zero();
  Vector rhs_b = Vector::Zero();
  double a_squares = 0.0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double u = (tau_s[i] - centre_s) / half_span_s;
    double power = 1.0;
    for (int k = 0; k < 2 * kTerms - 1; ++k) {
      power_sums[static_cast<std::size_t>(k)] += power;
      if (k < kTerms) {
        rhs_a[k] += power * a[i];
        rhs_b[k] += power * b[i];
      }
      power *= u;
    }
    a_squares += a[i] * a[i];
  }
  Matrix gram;
  for (int j = 0; j < kTerms; ++j) {
    for (int k = 0; k < kTerms; ++k) gram(j, k) = power_sums[static_cast<std::size_t>(j + k)];
  }
  const Eigen::LDLT<Matrix> ldlt(gram);
  if (ldlt.info() != Eigen::Success) return false;
  const auto pivots = ldlt.vectorD();
  if (!(pivots.minCoeff() > detail::kRankTolerance * pivots.maxCoeff())) return false;
  const Vector q_a = ldlt.solve(rhs_a);
  const Vector q_b = ldlt.solve(rhs_b);
  Vector phi_zero;
  phi_zero[0] = 1.0;
  for (int j = 1; j < kTerms; ++j) phi_zero[j] = phi_zero[j - 1] * (-centre_s / half_span_s);
  out.a_at_zero = q_a.dot(phi_zero);
  out.b_at_zero = q_b.dot(phi_zero);
  // |a - A q|^2 = a.a - q.(A^T a) at the least-squares solution.
  out.a_square_sum = std::fmax(0.0, a_squares - q_a.dot(rhs_a));
  return std::isfinite(out.a_at_zero) && std::isfinite(out.b_at_zero);
}

ParameterError file_error(const std::string& path, const std::string& what) {
  return ParameterError("calibration_file '" + path + "': " + what);
}

}  // namespace

EdgeCalibration::EdgeCalibration(const EdgeCalibrationConfig& config)
    : table_counts_(static_cast<std::size_t>(config.counts_per_rev), 0.0),
      first_counts_(static_cast<std::size_t>(config.counts_per_rev), 0.0),
      updates_(static_cast<std::size_t>(config.counts_per_rev), 0u),
      window_events_(config.window_events),
      memory_(config.memory),
      file_(config.file) {
  std::error_code ignored;
  if (!file_.empty() && std::filesystem::exists(file_, ignored)) {
    load(file_);  // absent: start from zero, write it at the end
  }
}

EdgeCalibration::~EdgeCalibration() {
  if (file_.empty()) return;
  try {
    save(file_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edgestamp: %s\n", e.what());
  }
}

void EdgeCalibration::learn(const EventHistory& history, double clock_hz) noexcept {
  const std::uint32_t w = window_events_;
  if (history.size() < w) return;
  const std::uint32_t middle_index = w / 2;
  const EdgeEvent middle = history.back(middle_index).event;

  // Both fits leave the middle event out, so that its own error does not pull them toward
  // it. The first uses the edges as they are; the second corrects the neighbours with the
  // first fits' table. Neither uses the table it updates: an estimate from positions
  // corrected by itself would feed back, and smooth errors, which no fit can tell from
  // motion, would drift without bound.
  std::array<double, kMaxWindowEvents> tau_s{};  // [0, w - 1) used
  std::array<double, kMaxWindowEvents> raw_counts{};
  std::array<double, kMaxWindowEvents> corrected_counts{};
  const double tick_s = 1.0 / clock_hz;
  std::uint32_t points = 0;
  const std::size_t size = table_counts_.size();
  std::size_t edge_index = index(history.back(0).event.edge);  // stepped along, no division
  for (std::uint32_t i = 0; i < w; ++i) {
    const EventHistory::Entry& entry = history.back(i);
    if (entry.lost) return;
    if (i > 0) {
      // Consecutive events step by one edge, or by none at a reversal (up through edge c
      // and back down through it); a jump means events are missing. The positions are the
      // edges crossed, so x(t) stays smooth through a reversal and the edges near the ends
      // of a stroke are learned too.
      const std::int64_t step = wrapping_sub(history.back(i - 1).event.edge, entry.event.edge);
      if (step > 1 || step < -1) return;
      if (step == 1) edge_index = edge_index == 0 ? size - 1 : edge_index - 1;
      if (step == -1) edge_index = edge_index + 1 == size ? 0 : edge_index + 1;
    }
    if (i == middle_index) continue;
    tau_s[points] = static_cast<double>(wrapping_sub(entry.event.ticks, middle.ticks)) * tick_s;
    raw_counts[points] = static_cast<double>(wrapping_sub(entry.event.edge, middle.edge));
    corrected_counts[points] = raw_counts[points] + first_counts_[edge_index];
    ++points;
  }

  TwoFits fits{};
  if (!fit_two(tau_s.data(), raw_counts.data(), corrected_counts.data(), points, fits)) return;
  // The residuals are the encoder errors of the other edges: a poor fit is no smooth motion.
  const double limit = kMaxResidualRmsCounts * kMaxResidualRmsCounts;
  if (!(fits.a_square_sum <= limit * (points - kLearningOrder - 1))) return;

  // Where the smooth motion through the neighbours says the middle edge really is. With o
  // the true offsets and L the leave-one-out fit, the first measures (I - L) o, the second
  // o - L (o - (I - L) o) = (I - L^2) o: L is small (~0.05) for errors that change from
  // edge to edge, so the second is within a few thousandths of them.
  const double first_counts = fits.a_at_zero;
  const double measured_counts = fits.b_at_zero;
  if (!(std::fabs(first_counts) < kMaxOffsetCounts) ||
      !(std::fabs(measured_counts) < kMaxOffsetCounts)) {
    return;
  }
  // Gain 1/k: the mean of the first `memory` measurements, then exponential forgetting.
  const std::size_t e = index(middle.edge);
  const std::uint32_t updates = updates_[e] < memory_ ? updates_[e] + 1 : memory_;
  const double gain = 1.0 / static_cast<double>(updates);
  first_counts_[e] += gain * (first_counts - first_counts_[e]);
  const double step_counts = gain * (measured_counts - table_counts_[e]);
  table_counts_[e] += step_counts;
  sum_counts_ += step_counts;
  if (updates == kMinUpdates && updates_[e] < kMinUpdates) ++calibrated_edges_;
  updates_[e] = updates;
}

void EdgeCalibration::save(const std::string& path) const {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw file_error(path, "cannot be written");
    out << kFileHeader << "\n"
        << "counts_per_rev " << table_counts_.size() << "\n"
        << "# edge offset_counts first_stage_counts updates\n";
    char line[128];
    for (std::size_t e = 0; e < table_counts_.size(); ++e) {
      std::snprintf(line, sizeof line, "%zu %.17g %.17g %u\n", e,
                    offset_counts(static_cast<std::int64_t>(e)), first_counts_[e], updates_[e]);
      out << line;
    }
    out.flush();
    if (!out) throw file_error(path, "write failed");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw file_error(path, "cannot be replaced");
  }
}

void EdgeCalibration::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw file_error(path, "cannot be read");
  std::string text;
  std::size_t line_number = 0;
  const auto next_line = [&]() {
    while (std::getline(in, text)) {
      ++line_number;
      if (!text.empty() && text[0] != '#') return true;
    }
    return false;
  };
  const auto at_line = [&](const std::string& what) {
    return file_error(path, "line " + std::to_string(line_number) + ": " + what);
  };

  if (!next_line() || text != kFileHeader) {
    throw at_line(std::string("not an edge calibration file (expected '") + kFileHeader + "')");
  }
  std::size_t counts = 0;
  std::string key;
  if (!next_line() || !(std::istringstream(text) >> key >> counts) || key != "counts_per_rev") {
    throw at_line("expected 'counts_per_rev N'");
  }
  if (counts != table_counts_.size()) {
    throw at_line("written for counts_per_rev " + std::to_string(counts) + ", this axis has " +
                  std::to_string(table_counts_.size()));
  }
  std::vector<double> offsets(counts);
  std::vector<double> first(counts);
  std::vector<std::uint32_t> updates(counts);
  for (std::size_t e = 0; e < counts; ++e) {
    if (!next_line()) {
      throw at_line("ends after " + std::to_string(e) + " of " + std::to_string(counts) + " edges");
    }
    std::size_t edge = 0;
    std::string rest;
    std::istringstream fields(text);
    if (!(fields >> edge >> offsets[e] >> first[e] >> updates[e]) || (fields >> rest) ||
        edge != e || !(std::fabs(offsets[e]) < kMaxTableOffsetCounts) ||
        !(std::fabs(first[e]) < kMaxTableOffsetCounts)) {
      throw at_line("expected '" + std::to_string(e) +
                    " <offset_counts> <first_stage_counts> <updates>', offsets |x| < 1");
    }
  }
  if (next_line()) throw at_line("more lines than counts_per_rev edges");
  sum_counts_ = 0.0;
  calibrated_edges_ = 0;
  for (std::size_t e = 0; e < counts; ++e) {
    table_counts_[e] = offsets[e];
    first_counts_[e] = first[e];
    updates_[e] = updates[e] < memory_ ? updates[e] : memory_;
    sum_counts_ += offsets[e];
    if (updates_[e] >= kMinUpdates) ++calibrated_edges_;
  }
}

}  // namespace edgestamp
