#include "driver_card_config.hpp"

#include <cmath>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/learned_state.hpp"

namespace edgestamp {
namespace {

// A driver names the parameter a message is about first ("counts_per_rev: -4: ...", or
// "card.axis 3: ..." for the host's own keys): the message goes to that key's line.
[[noreturn]] void fail_for_driver(const ConfigNode& card, const std::string& what) {
  const std::string driver_prefix = "card driver '";
  std::string detail = what;
  if (what.starts_with(driver_prefix)) {
    const std::size_t end = what.find("': ", driver_prefix.size());
    if (end != std::string::npos) detail = what.substr(end + 3);
  }
  if (detail.starts_with("card.")) {
    // The host's own keys ("card.paced_by: driver, but ..."): the message names the key.
    const std::string key = detail.substr(5, detail.find_first_of(" :", 5) - 5);
    if (card.has(key)) {
      const YAML::Mark mark = card.yaml()[key].Mark();
      throw ConfigError(location(card.file(), mark.is_null() ? 0 : mark.line + 1) + detail);
    }
  }
  if (const auto parameters = card.optional_child("parameters")) {
    for (const std::string& key : parameters->keys()) {
      if (detail.starts_with(key + ":") || detail.starts_with(key + " ")) {
        parameters->fail_at(key, what);
      }
    }
  }
  card.fail_at("driver", what);
}

}  // namespace

DriverCardSettings driver_card_settings(const ConfigNode& card) {
  DriverCardSettings s;
  s.driver = card.path_value("driver");
  if (s.driver.empty()) card.fail_at("driver", "the path of the driver's .so file is empty");
  if (const auto parameters = card.optional_child("parameters")) {
    if (!parameters->is_map()) parameters->fail("expected a map of key: value");
    for (const std::string& key : parameters->keys()) {
      // As text: the driver checks its own values and names the key.
      s.parameters.push_back({key, parameters->text(key)});
    }
  }
  s.options.axis = static_cast<std::uint32_t>(card.integer("axis", 0, 0, kMaxDriverAxes - 1));
  s.options.paced_by_driver = card.choice("paced_by", "host", {"host", "driver"}) == "driver";
  s.options.stall_timeout_s = card.positive_number("stall_timeout_s", 0.1);
  if (s.options.stall_timeout_s > 60) {
    card.fail_at("stall_timeout_s", "at most 60 s: the node must stay stoppable");
  }
  s.duration_s = card.has("duration_s") ? card.positive_number("duration_s") : 0.0;
  card.reject_unknown();
  return s;
}

std::unique_ptr<CounterCard> make_driver_card(const ConfigNode& card) {
  DriverCardSettings s = driver_card_settings(card);
  try {
    if (s.duration_s > 0) {
      const CardProperties p =
          CardDriverLibrary::open(s.driver)->describe(s.parameters, s.options.axis).card;
      const double samples = std::floor(s.duration_s * p.rate_hz);
      if (samples < 1 || samples > 9.2e18) {
        card.fail_at("duration_s", "must cover 1 .. 2^63 samples at the card's " +
                                       std::to_string(p.rate_hz) + " Hz");
      }
      s.options.max_samples = static_cast<std::uint64_t>(samples);
    }
    return open_driver_card(s.driver, s.parameters, s.options);
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    fail_for_driver(card, e.what());
  }
}

CardProperties driver_card_properties(const ConfigNode& card) {
  const DriverCardSettings s = driver_card_settings(card);
  try {
    return CardDriverLibrary::open(s.driver)->describe(s.parameters, s.options.axis).card;
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    fail_for_driver(card, e.what());
  }
}

std::string driver_card_identity(const ConfigNode& card) {
  const DriverCardSettings s = driver_card_settings(card);
  std::string identity =
      "driver=" + escaped_word(s.driver) + " axis=" + std::to_string(s.options.axis);
  for (const Parameter& p : s.parameters) {
    identity += " " + escaped_word(p.key) + "=" + escaped_word(p.value);
  }
  return identity;
}

}  // namespace edgestamp
