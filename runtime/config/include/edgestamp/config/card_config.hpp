// The `card` section of a configuration: a simulated card (encoder, errors, profile,
// registers, FIFO) or a replayed log. Shared by `compare` and the DDS card node.
#pragma once

#include <memory>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp {

// Reads every key of `card` (unknown keys are errors) and builds the card.
std::unique_ptr<CounterCard> make_card(const ConfigNode& card);

// The properties a card built from `card` reports (clock, rate, resolution, register widths),
// read from its keys alone: no file is read and nothing simulated, so a host on another
// machine than the card can check its estimators against the card it will serve.
CardProperties card_properties(const ConfigNode& card);

// The `profile` map: type sine | constant_velocity | constant_acceleration | trapezoid |
// vibration | chirp, with the type's keys.
std::shared_ptr<const sim::MotionProfile> make_profile(const ConfigNode& profile);

}  // namespace edgestamp
