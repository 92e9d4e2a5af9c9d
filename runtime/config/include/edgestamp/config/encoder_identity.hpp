// What identifies an axis's encoder to the host, read from its `card` section: the key a
// learned table is bound to (core/learned_state.hpp). A table is only right for the disc it was
// learned on and the capture that measured it, so the identity is the card's type and the keys
// that define those, with their defaults filled in; keys that do not change the disc (the
// controller rate, the motion profile, the run's duration, register offsets) are left out.
#pragma once

#include <string>

#include "edgestamp/config/config_node.hpp"

namespace edgestamp {

// "type=simulated lines=100 clock_hz=20000000 counter_bits=32 timestamp_bits=32
// errors.cycle_deg=3 errors.pulse_width_deg=7 errors.phase_deg=2 errors.eccentricity_arcmin=0
// errors.seed=1", or for a replay card "type=replay counts_per_rev=... clock_hz=...
// counter_bits=... timestamp_bits=... events=PATH" (values escaped: one word each). Reads only
// keys of the card's own type; a bad value throws the ConfigError make_card() would.
std::string encoder_identity(const ConfigNode& card);

}  // namespace edgestamp
