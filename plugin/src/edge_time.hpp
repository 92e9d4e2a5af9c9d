// Relative-time velocity estimation as in LinuxCNC's Mesa hostmot2 encoder driver: count
// change between two edges over the time between their time stamps, a one-count bound and a
// timeout while no edge comes, zero on a one-edge reversal. Details: docs/estimators.md.
#pragma once

#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

struct EdgeTimeConfig {
  double timeout_s = 0.5;  // no edge for this long: velocity 0 (hostmot2's vel-timeout)
};

class EdgeTimeEstimator final : public Estimator {
 public:
  // The config must already be validated (see strategy_registry.cpp).
  EdgeTimeEstimator(const Axis& axis, const EdgeTimeConfig& config);

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;

 private:
  // An event: time stamp, and the count after it (event stream) or the edge crossed
  // (register file); differences between same-direction events are the same either way.
  struct Edge {
    std::int64_t ticks;
    std::int64_t count;
  };

  void forget_events(std::int64_t sample_count) noexcept;
  void take_event_stream(const Sample& sample, std::uint32_t event_count, Estimate& out,
                         std::uint32_t& status) noexcept;
  void take_register_file(const Sample& sample, std::uint32_t event_count, Estimate& out,
                          std::uint32_t& status) noexcept;
  // The velocity of a span from -> to, in counts/s; false if it has no usable duration.
  bool span_velocity(const Edge& from, const Edge& to, double& velocity_counts_s) const noexcept;
  // A new span in the event stream: the velocity, and the acceleration against the last span;
  // false if the numbers overflowed (corrupt input).
  bool measure_span(const Edge& from, const Edge& to) noexcept;
  void apply_standstill_bound(std::int64_t sample_ticks, Estimate& out,
                              std::uint32_t& status) const noexcept;

  Axis axis_;
  double timeout_s_;

  bool started_ = false;
  bool register_file_ = false;  // the kind of samples seen last
  std::int64_t last_sample_ticks_ = 0;
  std::int64_t last_count_ = 0;  // the counter after the newest accepted event
  bool have_event_ = false;
  Edge newest_{};      // the newest accepted event (register file: the newest register)
  int direction_ = 0;  // +1 / -1: the way the newest event went
  bool have_span_ = false;
  Edge span_from_{};  // the span that gave the current velocity, for the acceleration
  Edge span_to_{};
  std::uint32_t spans_seen_ = 0;  // saturates at 2: enough for an acceleration
  double velocity_counts_s_ = 0.0;
  double acceleration_counts_s2_ = 0.0;
  Estimate last_estimate_{};
};

}  // namespace edgestamp
