// card.type: driver: the keys of a card read through a driver library (card_abi.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/card_driver.hpp"

namespace edgestamp {

// Every key a driver card may have, for reject_unknown().
inline const std::vector<std::string> kDriverCardKeys = {
    "type", "driver", "parameters", "axis", "paced_by", "stall_timeout_s", "duration_s"};

struct DriverCardSettings {
  std::string driver;                 // path of the .so
  std::vector<Parameter> parameters;  // card.parameters, as text, in file order
  DriverCardOptions options;
  double duration_s = 0;  // 0: until the driver ends
};

// Reads the keys (unknown ones are errors). The driver is not loaded.
DriverCardSettings driver_card_settings(const ConfigNode& card);

// Opens the card through its driver; errors name the config line of the key they are about.
std::unique_ptr<CounterCard> make_driver_card(const ConfigNode& card);

// What the driver describes for the card's axis, without opening it (a remote host's view).
CardProperties driver_card_properties(const ConfigNode& card);

// The parameters as one line, `key=value` separated by spaces, for the encoder fingerprint.
std::string driver_card_identity(const ConfigNode& card);

}  // namespace edgestamp
