// A counter card in simulation: an encoder with datasheet errors driven by a motion profile,
// transitions latched on a capture clock, wrapping registers and a bounded event FIFO.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp {

class SkipEventWindow;  // the card's register file (hardware skip): plugin-internal

struct SimulatedCardSettings {
  std::int64_t lines = 100;  // x4 decoding: 4 * lines counts per revolution
  sim::EncoderErrors errors;
  double clock_hz = 20e6;  // capture clock; a transition latches on the next clock edge
  double rate_hz = 1e3;    // controller sample rate; clock_hz / rate_hz must be an integer
  double duration_s = 10.0;
  RegisterWidths widths;
  std::uint64_t counter_offset = 0;    // raw counter = (count + offset) mod 2^bits
  std::uint64_t timestamp_offset = 0;  // raw ticks = (ticks + offset) mod 2^bits
  std::size_t fifo_depth = 64;         // events held per sample; overflow drops the oldest
  // Skip applied on the card, as the paper's card does: instead of a FIFO the card keeps
  // `registers` events selected by eq. (5) (plus always the newest) and delivers that
  // register file every sample. 0 registers: off (a plain event FIFO).
  std::uint32_t hardware_skip_registers = 0;
  std::uint32_t hardware_skip = 0;
  // Capture-clock jitter: each transition is latched at its time plus a Gaussian error of this
  // RMS (bounded at 3 RMS, never before the previous transition's latched time, always within
  // its own sample period: after the previous sample instant, at or before this one), drawn in
  // order from errors.seed's own stream: the disc is unchanged.
  double clock_jitter_ns = 0.0;
};

class SimulatedCard final : public CounterCard {
 public:
  // Throws Error for inconsistent settings (naming the key).
  SimulatedCard(const SimulatedCardSettings& settings,
                std::shared_ptr<const sim::MotionProfile> profile);
  // simulator_ refers to encoder_: the card stays where it was built.
  ~SimulatedCard() override;
  SimulatedCard(const SimulatedCard&) = delete;
  SimulatedCard& operator=(const SimulatedCard&) = delete;

  const CardProperties& properties() const override { return properties_; }
  bool next(RawBatch& batch) override;
  std::optional<std::uint64_t> total_samples() const override { return samples_; }

 private:
  std::int64_t latch_ticks(double t_s, std::int64_t sample_ticks) const;
  std::uint64_t raw_ticks(std::int64_t ticks) const;
  std::uint64_t raw_count(std::int64_t count) const;
  void latch_fifo(std::int64_t sample_ticks, RawBatch& batch);
  void latch_register_file(std::int64_t sample_ticks, RawBatch& batch);
  void add_jitter(double previous_sample_t_s, double sample_t_s);

 public:
  const sim::EncoderModel& encoder() const { return encoder_; }
  std::uint64_t sample_count() const { return samples_; }
  std::uint64_t events_dropped() const { return events_dropped_; }

 private:
  SimulatedCardSettings settings_;
  std::shared_ptr<const sim::MotionProfile> profile_;
  sim::EncoderModel encoder_;
  sim::EncoderSimulator simulator_;
  CardProperties properties_;
  std::int64_t ticks_per_sample_;
  std::uint64_t samples_;
  std::uint64_t next_sample_ = 0;
  std::uint64_t events_dropped_ = 0;
  std::vector<sim::Crossing> crossings_;
  std::unique_ptr<SkipEventWindow> registers_;  // hardware skip mode only
  std::int64_t count_before_;                   // counter before the next crossing
  std::mt19937_64 jitter_generator_;            // clock_jitter_ns > 0 only
  double last_latched_t_s_ = -1e300;            // the previous transition's jittered time
};

}  // namespace edgestamp
