#include "settings.hpp"

#include <linux/counter.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>

namespace edgestamp::linux_counter {

const char* const kParameterHelp =
    "device                required  path       /dev/counterN, or a FIFO or file of recorded "
    "struct counter_event records\n"
    "count                 0         [0, 255]   the Count whose value every event carries\n"
    "event                 change_of_state  overflow|underflow|overflow_underflow|threshold|"
    "index|change_of_state|capture or [0, 255]  the event type watched\n"
    "channel               0         [0, 255]   the event channel\n"
    "counts_per_rev        required  > 0        counts of one revolution\n"
    "counter_bits          32        16|32|64   the event value is masked to this width\n"
    "rate_hz               required  (0, 1e6]   the controller rate the card is read at\n"
    "fifo_depth            256       [1, 65536] most events delivered per sample; older ones "
    "are dropped and counted\n"
    "initial_count         0         [0, 2^counter_bits) or sysfs  the counter before the first "
    "event; sysfs: a character device's countN/count read at open\n"
    "initial_position_rad  0         finite     the position of initial_count\n"
    "sample_clock          monotonic monotonic|stream  monotonic: the sample instant is "
    "CLOCK_MONOTONIC at read(); stream: recorded time, one period per read()\n"
    "watch                 auto      auto|on|off  add the watch and enable events (auto: only "
    "on a character device)\n"
    "infer_lost            off       off|on     on: every event is one count (a per-edge "
    "stream, e.g. interrupt-cnt), so a value jumping by d > 1 lost d - 1 events\n";

namespace {

struct EventName {
  const char* name;
  std::uint8_t value;
};

constexpr EventName kEvents[] = {
    {"overflow", COUNTER_EVENT_OVERFLOW},
    {"underflow", COUNTER_EVENT_UNDERFLOW},
    {"overflow_underflow", COUNTER_EVENT_OVERFLOW_UNDERFLOW},
    {"threshold", COUNTER_EVENT_THRESHOLD},
    {"index", COUNTER_EVENT_INDEX},
    {"change_of_state", COUNTER_EVENT_CHANGE_OF_STATE},
    {"capture", COUNTER_EVENT_CAPTURE},
};

constexpr const char* kKeys[] = {
    "device",       "count",   "event",      "channel",       "counts_per_rev",
    "counter_bits", "rate_hz", "fifo_depth", "initial_count", "initial_position_rad",
    "sample_clock", "watch",   "infer_lost"};

std::string fail(std::string_view key, std::string_view value, std::string_view what) {
  std::string text(key);
  text.append(": ").append(value).append(": ").append(what);
  return text;
}

bool parse_unsigned(std::string_view text, std::uint64_t& out) {
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && end == last && !text.empty();
}

bool parse_real(std::string_view text, double& out) {
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && end == last && !text.empty() && std::isfinite(out);
}

// An unsigned integer in [min, max], or a message.
bool integer(std::string_view key, std::string_view value, std::uint64_t min, std::uint64_t max,
             std::uint64_t& out, std::string& error) {
  if (!parse_unsigned(value, out) || out < min || out > max) {
    error =
        fail(key, value,
             "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return false;
  }
  return true;
}

}  // namespace

bool parse_settings(const edgestamp_param* params, std::size_t count, Settings& settings,
                    std::string& error) {
  settings = Settings{};
  if (count > 0 && params == nullptr) {
    error = "parameters: null array with " + std::to_string(count) + " entries";
    return false;
  }
  bool seen[std::size(kKeys)] = {};
  std::string_view value_of[std::size(kKeys)];
  for (std::size_t i = 0; i < count; ++i) {
    if (params[i].key == nullptr || params[i].value == nullptr) {
      error = "parameter " + std::to_string(i) + ": null key or value";
      return false;
    }
    const std::string_view key = params[i].key;
    std::size_t k = 0;
    while (k < std::size(kKeys) && key != kKeys[k]) ++k;
    if (k == std::size(kKeys)) {
      error = std::string(key) +
              ": unknown parameter of linux_counter (known: device, count, event, channel, "
              "counts_per_rev, counter_bits, rate_hz, fifo_depth, initial_count, "
              "initial_position_rad, sample_clock, watch, infer_lost)";
      return false;
    }
    if (seen[k]) {
      error = std::string(key) + ": given twice";
      return false;
    }
    seen[k] = true;
    value_of[k] = params[i].value;
  }
  auto given = [&](std::string_view key, std::string_view& value) {
    for (std::size_t k = 0; k < std::size(kKeys); ++k) {
      if (key == kKeys[k]) {
        value = value_of[k];
        return seen[k];
      }
    }
    return false;
  };

  std::string_view value;
  if (!given("device", value)) {
    error =
        "device: required (a Generic Counter device such as /dev/counter0, or a FIFO or "
        "file of recorded struct counter_event records)";
    return false;
  }
  if (value.empty()) {
    error = "device: empty path";
    return false;
  }
  settings.device = std::string(value);

  std::uint64_t number = 0;
  if (given("count", value)) {
    if (!integer("count", value, 0, 255, number, error)) return false;
    settings.count = static_cast<std::uint8_t>(number);
  }
  if (given("channel", value)) {
    if (!integer("channel", value, 0, 255, number, error)) return false;
    settings.channel = static_cast<std::uint8_t>(number);
  }
  if (given("event", value)) {
    bool found = false;
    for (const EventName& event : kEvents) {
      if (value == event.name) {
        settings.event = event.value;
        found = true;
      }
    }
    // A number reaches event types newer than this machine's <linux/counter.h>.
    if (!found && parse_unsigned(value, number) && number <= 255) {
      settings.event = static_cast<std::uint8_t>(number);
      found = true;
    }
    if (!found) {
      error = fail("event", value,
                   "must be overflow, underflow, overflow_underflow, threshold, index, "
                   "change_of_state, capture or an event number in [0, 255]");
      return false;
    }
  }
  if (!given("counts_per_rev", value)) {
    error = "counts_per_rev: required (counts of one revolution, e.g. 4 x lines)";
    return false;
  }
  if (!parse_real(value, settings.counts_per_rev) || settings.counts_per_rev <= 0.0) {
    error = fail("counts_per_rev", value, "must be a positive number");
    return false;
  }
  if (given("counter_bits", value)) {
    if (value != "16" && value != "32" && value != "64") {
      error = fail("counter_bits", value, "must be 16, 32 or 64");
      return false;
    }
    settings.counter_bits = value == "16" ? 16 : value == "32" ? 32 : 64;
  }
  if (!given("rate_hz", value)) {
    error = "rate_hz: required (the controller rate the card node reads the card at)";
    return false;
  }
  if (!parse_real(value, settings.rate_hz) || settings.rate_hz <= 0.0 || settings.rate_hz > 1e6) {
    error = fail("rate_hz", value, "must be a number in (0, 1e6]");
    return false;
  }
  if (given("fifo_depth", value)) {
    if (!integer("fifo_depth", value, 1, 65536, number, error)) return false;
    settings.fifo_depth = static_cast<std::uint32_t>(number);
  }
  if (given("initial_count", value) && value == "sysfs") {
    settings.initial_count_from_sysfs = true;
  } else if (given("initial_count", value)) {
    if (!integer("initial_count", value, 0, settings.counter_mask(), number, error)) {
      error.append(" (counter_bits ").append(std::to_string(settings.counter_bits)).append(")");
      return false;
    }
    settings.initial_count = number;
  }
  if (given("initial_position_rad", value) && !parse_real(value, settings.initial_position_rad)) {
    error = fail("initial_position_rad", value, "must be a finite number");
    return false;
  }
  if (given("sample_clock", value)) {
    if (value == "monotonic") {
      settings.sample_clock = SampleClock::kMonotonic;
    } else if (value == "stream") {
      settings.sample_clock = SampleClock::kStream;
    } else {
      error = fail("sample_clock", value, "must be monotonic or stream");
      return false;
    }
  }
  if (given("watch", value)) {
    if (value == "auto") {
      settings.watch = Watch::kAuto;
    } else if (value == "on") {
      settings.watch = Watch::kOn;
    } else if (value == "off") {
      settings.watch = Watch::kOff;
    } else {
      error = fail("watch", value, "must be auto, on or off");
      return false;
    }
  }
  if (given("infer_lost", value)) {
    if (value != "on" && value != "off") {
      error = fail("infer_lost", value, "must be off or on");
      return false;
    }
    settings.infer_lost = value == "on";
  }
  return true;
}

edgestamp_card_properties properties_of(const Settings& settings) {
  edgestamp_card_properties properties;
  std::memset(&properties, 0, sizeof properties);
  properties.axis_count = 1;
  properties.counter_bits = settings.counter_bits;
  // The kernel's ktime_get_ns(): nanoseconds of CLOCK_MONOTONIC in a u64, which does not wrap
  // in 584 years of uptime.
  properties.timestamp_bits = 64;
  properties.fifo_depth = settings.fifo_depth;
  properties.flags = 0;  // host-paced: read() returns at once with what arrived
  properties.clock_hz = 1e9;
  properties.rate_hz = settings.rate_hz;
  properties.counts_per_rev = settings.counts_per_rev;
  properties.initial_position_rad = settings.initial_position_rad;
  return properties;
}

}  // namespace edgestamp::linux_counter
