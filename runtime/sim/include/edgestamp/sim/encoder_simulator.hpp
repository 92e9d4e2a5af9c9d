// An incremental encoder driven by a motion profile, and a counter card that time-stamps
// its transitions. Event times are the true crossing instants, solved to machine precision,
// then latched on the capture clock; nothing is stepped on a coarse grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgestamp/estimator.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp::sim {

struct Crossing {
  double t_s;
  std::int64_t count_after;
};

// Finds every edge crossing of the profile. With x the position in counts and pos(e) the
// position of edge e, the counter reads c while pos(c) <= x < pos(c + 1): rising through
// pos(c + 1) it reads c + 1, falling below pos(c) it reads c - 1.
//
// `max_step_s` must be short enough that the velocity changes sign at most once per step:
// each step is split at its one reversal into monotone pieces, and two reversals inside a
// step would hide the crossings between them. max_step_for() gives a safe value.
class EncoderSimulator {
 public:
  // An ideal encoder with any (also non-integer) scale: pos(e) = e.
  EncoderSimulator(const MotionProfile& profile, double counts_per_rad, double start_s,
                   double max_step_s);
  // A real encoder: pos(e) = model.edge_position_counts(e), counts_per_rad from the model.
  // Both `profile` and `model` are kept by reference and must outlive the simulator.
  EncoderSimulator(const MotionProfile& profile, const EncoderModel& model, double start_s,
                   double max_step_s);
  EncoderSimulator(const MotionProfile& profile, EncoderModel&& model, double start_s,
                   double max_step_s) = delete;

  // All crossings in (now, t_to_s], appended in time order.
  void advance(double t_to_s, std::vector<Crossing>& out);
  std::int64_t count() const { return count_; }
  double counts_per_rad() const { return counts_per_rad_; }
  double edge_position_counts(std::int64_t edge) const {
    return model_ != nullptr ? model_->edge_position_counts(edge) : static_cast<double>(edge);
  }

 private:
  std::int64_t initial_count(double start_s) const;
  double position_counts(double t_s) const;
  double velocity_counts(double t_s) const;
  void monotone_piece(double t_a, double t_b, std::vector<Crossing>& out);
  double solve_crossing(double t_a, double t_b, double edge_counts, bool rising) const;

  const MotionProfile& profile_;
  const EncoderModel* model_;  // null: ideal encoder at counts_per_rad_
  double counts_per_rad_;
  double max_step_s_;
  double now_s_;
  std::int64_t count_;
};

// The step simulate_batches uses: an eighth of the sample period, and at most a sixteenth of
// the profile's shortest period so fast oscillations still reverse at most once per step.
double max_step_for(const MotionProfile& profile, double sample_period_s);

// One controller sample as an ideal card delivers it, with the profile's truth at the sample.
struct Batch {
  double t_s;
  std::int64_t sample_ticks;
  std::int64_t sample_count;
  std::vector<Event> events;
  MotionState truth;

  Sample view() const {
    return {sample_ticks,
            sample_count,
            events.data(),
            static_cast<std::uint32_t>(events.size()),
            0,
            0,
            0};
  }
};

struct CardTiming {
  double clock_hz = 20e6;  // capture clock (50 ns)
  double rate_hz = 1e3;    // controller sample rate; clock_hz / rate_hz should be an integer
};

// Samples k = 0..samples-1 at t = k / rate_hz. A transition is latched on the first clock
// edge at or after it, as a counter's capture register does. The first overload is an ideal
// encoder of any scale, the second a real one (see EncoderModel).
std::vector<Batch> simulate_batches(const MotionProfile& profile, double counts_per_rad,
                                    const CardTiming& timing, std::size_t samples);
std::vector<Batch> simulate_batches(const MotionProfile& profile, const EncoderModel& model,
                                    const CardTiming& timing, std::size_t samples);

}  // namespace edgestamp::sim
