// An incremental encoder driven by a motion profile, and a counter card that time-stamps
// its transitions. Event times are the true crossing instants, solved to machine precision,
// then latched on the capture clock; nothing is stepped on a coarse grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgestamp/estimator.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp::sim {

struct Crossing {
  double t_s;
  std::int64_t count_after;
};

// Finds every edge crossing of the profile. Edge e sits at position e counts (an ideal
// encoder); the counter reads floor(position in counts).
class EncoderSimulator {
 public:
  // `max_step_s` must be short enough that the velocity changes sign at most once per step.
  EncoderSimulator(const MotionProfile& profile, double counts_per_rad, double start_s,
                   double max_step_s);

  // All crossings in (now, t_to_s], appended in time order.
  void advance(double t_to_s, std::vector<Crossing>& out);
  std::int64_t count() const { return count_; }

 private:
  double position_counts(double t_s) const;
  double velocity_counts(double t_s) const;
  void monotone_piece(double t_a, double t_b, std::vector<Crossing>& out);
  double solve_crossing(double t_a, double t_b, double edge_counts, bool rising) const;

  const MotionProfile& profile_;
  double counts_per_rad_;
  double max_step_s_;
  double now_s_;
  std::int64_t count_;
};

// One controller sample as an ideal card delivers it, with the profile's truth at the sample.
struct Batch {
  double t_s;
  std::int64_t sample_ticks;
  std::int64_t sample_count;
  std::vector<Event> events;
  MotionState truth;

  Sample view() const {
    return {sample_ticks, sample_count, events.data(), static_cast<std::uint32_t>(events.size()),
            0};
  }
};

struct CardTiming {
  double clock_hz = 20e6;  // capture clock (50 ns)
  double rate_hz = 1e3;    // controller sample rate; clock_hz / rate_hz should be an integer
};

// Samples k = 0..samples-1 at t = k / rate_hz. A transition is latched on the first clock
// edge at or after it, as a counter's capture register does.
std::vector<Batch> simulate_batches(const MotionProfile& profile, double counts_per_rad,
                                    const CardTiming& timing, std::size_t samples);

}  // namespace edgestamp::sim
