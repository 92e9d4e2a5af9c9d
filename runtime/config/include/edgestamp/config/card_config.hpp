// The `card` section of a configuration: a simulated card (encoder, errors, profile,
// registers, FIFO) or a replayed log. Shared by `compare` and the DDS card node.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp {

// card.type: simulated (the default), replay or driver.
std::string card_type(const ConfigNode& card);

// Reads every key of `card` (unknown keys are errors) and builds the card. Every card is read
// through the card-driver ABI (core/card_driver.hpp): a driver library's, or an in-tree
// simulated or replayed card adapted to it.
std::unique_ptr<CounterCard> make_card(const ConfigNode& card);

// The properties a card built from `card` reports (clock, rate, resolution, register widths),
// read from its keys alone: no file is read and nothing simulated, so a host on another
// machine than the card can check its estimators against the card it will serve.
CardProperties card_properties(const ConfigNode& card);

// How much a card built from `card` delivers and keeps, from its keys alone (nothing is
// read or simulated), for the resource limits of whoever keeps its samples (compare).
struct CardSize {
  // Samples it delivers: a simulated card's floor(duration_s * rate_hz) (as a double: it may
  // be far beyond any integer type), a replay's `samples`; empty for a replay through the
  // last event of its log, which only reading the log tells.
  std::optional<double> samples;
  std::string key;   // the key that sets it ("duration_s", "samples")
  std::string what;  // for messages: "1e+09 s at 1000 Hz", "samples 18446744073709551615"
  // A simulated encoder's table of true edge positions (8 bytes per count of a revolution),
  // which compare keeps per scenario for edge_errors.csv.
  std::uint64_t edge_table_bytes = 0;
};
CardSize card_size(const ConfigNode& card);

// A simulated card's `errors` map (cycle_deg, pulse_width_deg, phase_deg, slit_width_deg,
// eccentricity_arcmin, eccentricity2_arcmin, seed), the defaults for keys not given; unknown
// keys are errors. No `errors` key: the defaults.
sim::EncoderErrors encoder_errors(const ConfigNode& card);

// The `profile` map: type sine | constant_velocity | constant_acceleration | trapezoid |
// vibration | chirp, with the type's keys.
std::shared_ptr<const sim::MotionProfile> make_profile(const ConfigNode& profile);

}  // namespace edgestamp
