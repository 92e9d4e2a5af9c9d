#include "edgestamp/config/encoder_identity.hpp"

#include <cstdio>

#include "driver_card_config.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "edgestamp/sim/simulated_card.hpp"

namespace edgestamp {

namespace {

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// As card_config.cpp reads them (the same keys, defaults and ranges), so that writing a
// default out does not change the identity.
std::string bits(const ConfigNode& card, const std::string& key) {
  return card.choice(key, "32", {"16", "32", "64"});
}

}  // namespace

std::string encoder_identity(const ConfigNode& card) {
  const std::string type = card_type(card);
  if (type == "driver") return "type=driver " + driver_card_identity(card);
  if (type == "replay") {
    return "type=replay counts_per_rev=" + number_text(card.positive_number("counts_per_rev")) +
           " clock_hz=" + number_text(card.positive_number("clock_hz")) +
           " counter_bits=" + bits(card, "counter_bits") +
           " timestamp_bits=" + bits(card, "timestamp_bits") +
           " events=" + escaped_word(card.text("events", ""));
  }
  const SimulatedCardSettings defaults;
  const sim::EncoderErrors errors = encoder_errors(card);
  // The disc's terms added in issue 17 only when set: every earlier table's fingerprint holds.
  std::string later_terms;
  if (errors.slit_width_deg != 0.0) {
    later_terms += " errors.slit_width_deg=" + number_text(errors.slit_width_deg);
  }
  if (errors.eccentricity2_arcmin != 0.0) {
    later_terms += " errors.eccentricity2_arcmin=" + number_text(errors.eccentricity2_arcmin);
  }
  return "type=simulated lines=" +
         std::to_string(card.integer("lines", defaults.lines, 1, 10'000'000)) +
         " clock_hz=" + number_text(card.positive_number("clock_hz", defaults.clock_hz)) +
         " counter_bits=" + bits(card, "counter_bits") +
         " timestamp_bits=" + bits(card, "timestamp_bits") +
         " errors.cycle_deg=" + number_text(errors.cycle_deg) +
         " errors.pulse_width_deg=" + number_text(errors.pulse_width_deg) +
         " errors.phase_deg=" + number_text(errors.phase_deg) +
         " errors.eccentricity_arcmin=" + number_text(errors.eccentricity_arcmin) +
         " errors.seed=" + std::to_string(errors.seed) + later_terms;
}

}  // namespace edgestamp
