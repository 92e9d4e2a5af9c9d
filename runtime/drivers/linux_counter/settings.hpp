// The Linux counter driver's parameters: text key/values checked into typed settings.
#ifndef EDGESTAMP_DRIVERS_LINUX_COUNTER_SETTINGS_HPP
#define EDGESTAMP_DRIVERS_LINUX_COUNTER_SETTINGS_HPP

#include <cstddef>
#include <cstdint>
#include <string>

#include "edgestamp/card_abi.h"

namespace edgestamp::linux_counter {

enum class SampleClock { kMonotonic, kStream };
enum class Watch { kAuto, kOn, kOff };

struct Settings {
  std::string device;
  std::uint8_t count = 0;
  std::uint8_t event = 5;  // COUNTER_EVENT_CHANGE_OF_STATE
  std::uint8_t channel = 0;
  double counts_per_rev = 0.0;
  std::uint32_t counter_bits = 32;
  double rate_hz = 0.0;
  std::uint32_t fifo_depth = 256;
  std::uint64_t initial_count = 0;
  bool initial_count_from_sysfs = false;  // read at open from the device's sysfs count
  double initial_position_rad = 0.0;
  SampleClock sample_clock = SampleClock::kMonotonic;
  Watch watch = Watch::kAuto;
  bool infer_lost = false;

  std::uint64_t counter_mask() const {
    return counter_bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << counter_bits) - 1;
  }
};

// The parameters as the descriptor lists them: "key  default  range  meaning" per line.
extern const char* const kParameterHelp;

// Parses and range-checks every parameter. Returns false with a one-line message
// ("counts_per_rev: -4: must be a positive number") naming the key. Never throws
// std::exception subclasses other than std::bad_alloc (the caller catches everything).
bool parse_settings(const edgestamp_param* params, std::size_t count, Settings& settings,
                    std::string& error);

// What the card reports, from the settings alone.
edgestamp_card_properties properties_of(const Settings& settings);

}  // namespace edgestamp::linux_counter

#endif
