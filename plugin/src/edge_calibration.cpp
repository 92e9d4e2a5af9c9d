#include "edge_calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "edge_calibration_fit.hpp"
#include "parameters.hpp"

namespace edgestamp {

using edge_fit::fit_two;
using edge_fit::kPolynomialTerms;
using edge_fit::TwoFits;

namespace {

constexpr const char* kFileHeader = "edgestamp-edge-calibration 1";
// A fit this poor (RMS residual, counts, with the per-type constants) is no smooth motion.
// What the type constants leave of the encoder errors is the line-spacing error, RMS C/sqrt 12:
// 0.010 counts at the datasheet-typical C = 3 degrees e, 0.018 at the maximum 5.5. Smooth
// motions gave <= 0.03, a trapezoid's acceleration steps and dwells 0.05 to 0.5 counts.
constexpr double kMaxResidualRmsCounts = 0.05;
// An edge can be off by less than half a count, or its neighbours would swap; a table entry
// (the mean-free offset) by less than one.
constexpr double kMaxOffsetCounts = 0.5;
constexpr double kMaxTableOffsetCounts = 1.0;
// A window must span at least this many edges, so that each edge type is at two positions
// at least: over fewer, one constant per type fits any motion (a 2-count dither crosses only
// 4 edges, one of each type, and the fit "learned" +-0.5 counts with no residual at all).
constexpr std::int64_t kMinSpanCounts = 8;

}  // namespace

EdgeCalibration::EdgeCalibration(const EdgeCalibrationConfig& config)
    : table_counts_(static_cast<std::size_t>(config.counts_per_rev), 0.0),
      first_counts_(static_cast<std::size_t>(config.counts_per_rev), 0.0),
      updates_(static_cast<std::size_t>(config.counts_per_rev), 0u),
      types_(config.counts_per_rev % 4 == 0 ? 4 : 1),
      window_events_(config.window_events),
      memory_(config.memory),
      learns_per_update_(config.learns_per_update) {
  for (std::size_t e = 0; e < table_counts_.size(); ++e) ++type_edges_[type_of(e)];
}

void EdgeCalibration::learn_within_budget(const EventHistory& history, double clock_hz) noexcept {
  const std::uint32_t w = window_events_;
  if (history.size() >= w && calibrated(history.back(w / 2).event.edge)) {
    if (tracking_left_ == 0) return;
    --tracking_left_;
  }
  --learns_left_;
  if (history.size() < w) return;
  // A stroke shorter than the window, or a dwell or an acceleration step inside it, is no
  // smooth motion over w events; half as many around the same middle event often are
  // (a 32-count back-and-forth move is learned only this way). At most two fits: bounded.
  if (learn_window(history, clock_hz, 0, w) != Outcome::kNotSmooth) return;
  const std::uint32_t short_events = (w / 2) | 1u;
  if (short_events < kMinFallbackEvents) return;
  learn_window(history, clock_hz, w / 2 - short_events / 2, short_events);
}

EdgeCalibration::Outcome EdgeCalibration::learn_window(const EventHistory& history, double clock_hz,
                                                       std::uint32_t newest,
                                                       std::uint32_t w) noexcept {
  const std::uint32_t middle_index = newest + w / 2;
  const EdgeEvent middle = history.back(middle_index).event;

  // Both fits leave the middle event out, so that its own error does not pull them toward
  // it. The first uses the edges as they are; the second corrects the neighbours with the
  // first fits' table. Neither uses the table it updates: an estimate from positions
  // corrected by itself would feed back, and smooth errors, which no fit can tell from
  // motion, would drift without bound.
  // [0, w - 1) written and read; not zeroed (3 kB per learning).
  std::array<double, kMaxWindowEvents> tau_s;
  std::array<double, kMaxWindowEvents> raw_counts;
  std::array<double, kMaxWindowEvents> corrected_counts;
  std::array<std::uint8_t, kMaxWindowEvents> type;
  const double tick_s = 1.0 / clock_hz;
  std::uint32_t points = 0;
  const std::size_t size = table_counts_.size();
  std::size_t edge_index = index(history.back(newest).event.edge);  // stepped, no division
  std::int64_t lowest = 0;  // edges relative to the middle one
  std::int64_t highest = 0;
  for (std::uint32_t i = newest; i < newest + w; ++i) {
    const EventHistory::Entry& entry = history.back(i);
    if (entry.lost) return Outcome::kUnusable;
    if (i > newest) {
      // Consecutive events step by one edge, or by none at a reversal (up through edge c
      // and back down through it); a jump means events are missing. The positions are the
      // edges crossed, so x(t) stays smooth through a reversal and the edges near the ends
      // of a stroke are learned too.
      const std::int64_t step = wrapping_sub(history.back(i - 1).event.edge, entry.event.edge);
      if (step > 1 || step < -1) return Outcome::kUnusable;
      if (step == 1) edge_index = edge_index == 0 ? size - 1 : edge_index - 1;
      if (step == -1) edge_index = edge_index + 1 == size ? 0 : edge_index + 1;
    }
    if (i == middle_index) continue;
    const std::int64_t relative = wrapping_sub(entry.event.edge, middle.edge);
    lowest = std::min(lowest, relative);
    highest = std::max(highest, relative);
    tau_s[points] = static_cast<double>(wrapping_sub(entry.event.ticks, middle.ticks)) * tick_s;
    raw_counts[points] = static_cast<double>(relative);
    corrected_counts[points] = raw_counts[points] + first_counts_[edge_index];
    type[points] = static_cast<std::uint8_t>(type_of(edge_index));
    ++points;
  }

  if (types_ == 4 && highest - lowest < kMinSpanCounts) return Outcome::kUnusable;

  TwoFits fits{};
  if (!fit_two(tau_s.data(), raw_counts.data(), corrected_counts.data(), type.data(), points,
               types_, fits)) {
    return Outcome::kUnusable;  // e.g. fewer distinct edges than the fit has terms
  }
  // The residuals are the line-spacing errors of the other edges and whatever motion the
  // polynomial misses: a poor fit is no smooth motion (a dwell, an acceleration step, an
  // impact, a wrong counts_per_rev).
  const double dof =
      static_cast<double>(points) - kPolynomialTerms - static_cast<double>(types_) + 1;
  const double limit = kMaxResidualRmsCounts * kMaxResidualRmsCounts;
  if (!(dof > 0.0) || !(fits.a_square_sum <= limit * dof)) return Outcome::kNotSmooth;

  // Where the smooth motion through the neighbours says the middle edge really is. With o
  // the true offsets and L the leave-one-out fit, the first measures (I - L) o, the second
  // o - L (o - (I - L) o) = (I - L^2) o: L is small (~0.05) for errors that change from
  // edge to edge, so the second is within a few thousandths of them.
  const double first_counts = fits.a_at_zero;
  const double measured_counts = fits.b_at_zero;
  if (!(std::fabs(first_counts) < kMaxOffsetCounts) ||
      !(std::fabs(measured_counts) < kMaxOffsetCounts)) {
    return Outcome::kUnusable;
  }
  // Gain 1/k: the mean of the first `memory` measurements, then exponential forgetting.
  const std::size_t e = index(middle.edge);
  const std::size_t t = type_of(e);
  const std::uint32_t updates = updates_[e] < memory_ ? updates_[e] + 1 : memory_;
  const double gain = 1.0 / static_cast<double>(updates);
  first_counts_[e] += gain * (first_counts - first_counts_[e]);
  const double step_counts = gain * (measured_counts - table_counts_[e]);
  table_counts_[e] += step_counts;
  if (updates_[e] == 0) ++type_learned_[t];
  type_sum_counts_[t] += step_counts;
  if (updates == kMinUpdates && updates_[e] < kMinUpdates) ++calibrated_edges_;
  updates_[e] = updates;
  update_prior();
  learned_since_restore_ = true;
  ++learnings_;
  return Outcome::kLearned;
}

void EdgeCalibration::update_prior() noexcept {
  double sum_counts = 0.0;
  for (std::size_t t = 0; t < types_; ++t) {
    prior_counts_[t] =
        type_learned_[t] > 0 ? type_sum_counts_[t] / static_cast<double>(type_learned_[t]) : 0.0;
    sum_counts += type_sum_counts_[t] +
                  static_cast<double>(type_edges_[t] - type_learned_[t]) * prior_counts_[t];
  }
  mean_counts_ = sum_counts / static_cast<double>(table_counts_.size());
}

std::string EdgeCalibration::to_text() const {
  std::string out = std::string(kFileHeader) + "\ncounts_per_rev " +
                    std::to_string(table_counts_.size()) +
                    "\n# edge offset_counts first_stage_counts updates\n";
  char line[128];
  for (std::size_t e = 0; e < table_counts_.size(); ++e) {
    std::snprintf(line, sizeof line, "%zu %.17g %.17g %u\n", e,
                  offset_counts(static_cast<std::int64_t>(e)), first_counts_[e], updates_[e]);
    out += line;
  }
  return out;
}

std::string EdgeCalibration::from_text(const std::string& state) try {
  std::istringstream in(state);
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
    return ParameterError("line " + std::to_string(line_number) + ": " + what);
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
  calibrated_edges_ = 0;
  type_learned_ = {};
  type_sum_counts_ = {};
  for (std::size_t e = 0; e < counts; ++e) {
    table_counts_[e] = offsets[e];
    first_counts_[e] = first[e];
    updates_[e] = updates[e] < memory_ ? updates[e] : memory_;
    if (updates_[e] > 0) {
      ++type_learned_[type_of(e)];
      type_sum_counts_[type_of(e)] += offsets[e];
    }
    if (updates_[e] >= kMinUpdates) ++calibrated_edges_;
  }
  update_prior();
  learned_since_restore_ = false;
  return {};
} catch (const ParameterError& e) {
  return e.what();
}

}  // namespace edgestamp
