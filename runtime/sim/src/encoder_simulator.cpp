#include "edgestamp/sim/encoder_simulator.hpp"

#include <cmath>
#include <utility>

namespace edgestamp::sim {

EncoderSimulator::EncoderSimulator(const MotionProfile& profile, double counts_per_rad,
                                   double start_s, double max_step_s)
    : profile_(profile),
      model_(nullptr),
      counts_per_rad_(counts_per_rad),
      max_step_s_(max_step_s),
      now_s_(start_s),
      count_(initial_count(start_s)) {}

EncoderSimulator::EncoderSimulator(const MotionProfile& profile, const EncoderModel& model,
                                   double start_s, double max_step_s)
    : profile_(profile),
      model_(&model),
      counts_per_rad_(model.counts_per_rad()),
      max_step_s_(max_step_s),
      now_s_(start_s),
      count_(initial_count(start_s)) {}

std::int64_t EncoderSimulator::initial_count(double start_s) const {
  // Edge offsets are below half a count, so floor(x) is at most one step from the answer.
  const double x = position_counts(start_s);
  auto count = static_cast<std::int64_t>(std::floor(x));
  while (edge_position_counts(count) > x) --count;
  while (edge_position_counts(count + 1) <= x) ++count;
  return count;
}

double EncoderSimulator::position_counts(double t_s) const {
  return profile_.at(t_s).position_rad * counts_per_rad_;
}

double EncoderSimulator::velocity_counts(double t_s) const {
  return profile_.at(t_s).velocity_rad_s * counts_per_rad_;
}

void EncoderSimulator::advance(double t_to_s, std::vector<Crossing>& out) {
  while (now_s_ < t_to_s) {
    const double t_a = now_s_;
    const double t_b = std::fmin(t_to_s, t_a + max_step_s_);
    const double v_a = velocity_counts(t_a);
    const double v_b = velocity_counts(t_b);
    if ((v_a > 0.0 && v_b < 0.0) || (v_a < 0.0 && v_b > 0.0)) {
      // A reversal inside the step: split at the extremum so each piece is monotone.
      double lo = t_a;
      double hi = t_b;
      for (int i = 0; i < 200 && hi - lo > 1e-16 * std::fmax(1.0, std::fabs(hi)); ++i) {
        const double mid = 0.5 * (lo + hi);
        ((velocity_counts(mid) > 0.0) == (v_a > 0.0) ? lo : hi) = mid;
      }
      monotone_piece(t_a, lo, out);
      monotone_piece(lo, t_b, out);
    } else {
      monotone_piece(t_a, t_b, out);
    }
    now_s_ = t_b;
  }
}

void EncoderSimulator::monotone_piece(double t_a, double t_b, std::vector<Crossing>& out) {
  const double x_b = position_counts(t_b);
  // The invariant pos(count_) <= x < pos(count_ + 1) holds at t_a; on a monotone piece the
  // next edge up is count_ + 1 and the next edge down is count_ itself.
  while (edge_position_counts(count_ + 1) <= x_b) {
    const double edge = edge_position_counts(count_ + 1);
    out.push_back({solve_crossing(t_a, t_b, edge, true), ++count_});
  }
  while (edge_position_counts(count_) > x_b) {
    const double edge = edge_position_counts(count_);
    out.push_back({solve_crossing(t_a, t_b, edge, false), --count_});
  }
}

double EncoderSimulator::solve_crossing(double t_a, double t_b, double edge_counts,
                                        bool rising) const {
  // Safeguarded Newton on a bracket where x - edge changes sign: Newton's quadratic
  // convergence gives the crossing to the last bit, bisection keeps it inside the bracket.
  double lo = t_a;
  double hi = t_b;
  double t = 0.5 * (lo + hi);
  for (int i = 0; i < 200; ++i) {
    const double f = position_counts(t) - edge_counts;
    if (f == 0.0) return t;
    const bool before = rising ? f < 0.0 : f > 0.0;
    (before ? lo : hi) = t;
    const double v = velocity_counts(t);
    double next = v != 0.0 ? t - f / v : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double tolerance_s = 2e-16 * std::fmax(1e-3, std::fabs(t));
    if (std::fabs(next - t) <= tolerance_s || hi - lo <= tolerance_s) return next;
    t = next;
  }
  return 0.5 * (lo + hi);
}

double max_step_for(const MotionProfile& profile, double sample_period_s) {
  return std::fmin(sample_period_s / 8.0, profile.shortest_period_s() / 16.0);
}

namespace {

std::vector<Batch> run_card(EncoderSimulator& encoder, const MotionProfile& profile,
                            const CardTiming& timing, std::size_t samples) {
  const double period_s = 1.0 / timing.rate_hz;
  const auto ticks_per_sample = static_cast<std::int64_t>(std::llround(timing.clock_hz * period_s));
  std::vector<Batch> batches;
  batches.reserve(samples);
  std::vector<Crossing> crossings;
  for (std::size_t k = 0; k < samples; ++k) {
    const std::int64_t sample_ticks = static_cast<std::int64_t>(k) * ticks_per_sample;
    const double t_s = static_cast<double>(sample_ticks) / timing.clock_hz;
    crossings.clear();
    encoder.advance(t_s, crossings);
    Batch batch{t_s, sample_ticks, encoder.count(), {}, profile.at(t_s)};
    batch.events.reserve(crossings.size());
    for (const Crossing& c : crossings) {
      auto ticks = static_cast<std::int64_t>(std::ceil(c.t_s * timing.clock_hz));
      if (ticks > sample_ticks) ticks = sample_ticks;  // rounding at the sample instant itself
      batch.events.push_back({ticks, c.count_after});
    }
    batches.push_back(std::move(batch));
  }
  return batches;
}

}  // namespace

std::vector<Batch> simulate_batches(const MotionProfile& profile, double counts_per_rad,
                                    const CardTiming& timing, std::size_t samples) {
  EncoderSimulator encoder(profile, counts_per_rad, 0.0,
                           max_step_for(profile, 1.0 / timing.rate_hz));
  return run_card(encoder, profile, timing, samples);
}

std::vector<Batch> simulate_batches(const MotionProfile& profile, const EncoderModel& model,
                                    const CardTiming& timing, std::size_t samples) {
  EncoderSimulator encoder(profile, model, 0.0, max_step_for(profile, 1.0 / timing.rate_hz));
  return run_card(encoder, profile, timing, samples);
}

}  // namespace edgestamp::sim
