// A minimal counter-card driver (card_abi.h): an ideal x4 quadrature encoder turning at a
// constant speed, latched on a 10 MHz capture clock into 32-bit registers. A real driver
// replaces read() with what its hardware latched since the previous call; everything else
// (parameters, describe, open, the buffer rules) stays as here.
//
// Parameters: lines (default 500), velocity_rad_s (default 3.0), rate_hz (default 1000).
#include <edgestamp/card_abi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {

constexpr double kClockHz = 10e6;
constexpr double kTwoPi = 6.283185307179586;

struct Settings {
  double lines = 500;
  double velocity_rad_s = 3.0;
  double rate_hz = 1000;
};

struct Card {
  Settings settings;
  unsigned long long sample = 0;  // the next sample k, at k / rate_hz
  long long count = 0;            // edges crossed so far
};

void fail(char* error, size_t size, const char* key, const char* value, const char* why) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s: %s: %s", key, value, why);
}

// Every value is checked and named: the host puts the config file's line in front.
bool parse(const edgestamp_param* params, size_t count, Settings& s, char* error, size_t size) {
  for (size_t i = 0; i < count; ++i) {
    const char* key = params[i].key;
    const char* value = params[i].value;
    char* end = nullptr;
    const double number = std::strtod(value, &end);
    const bool finite = end != value && *end == '\0' && std::isfinite(number);
    if (std::strcmp(key, "lines") == 0) {
      if (!finite || number < 1 || number > 1e6 || number != std::floor(number)) {
        fail(error, size, key, value, "must be a whole number of lines in [1, 1e6]");
        return false;
      }
      s.lines = number;
    } else if (std::strcmp(key, "velocity_rad_s") == 0) {
      if (!finite || std::fabs(number) > 1e4) {
        fail(error, size, key, value, "must be a number in [-1e4, 1e4]");
        return false;
      }
      s.velocity_rad_s = number;
    } else if (std::strcmp(key, "rate_hz") == 0) {
      if (!finite || number < 1 || number > 100e3) {
        fail(error, size, key, value, "must be a number in [1, 1e5]");
        return false;
      }
      s.rate_hz = number;
    } else {
      fail(error, size, key, value, "unknown parameter (known: lines, velocity_rad_s, rate_hz)");
      return false;
    }
  }
  return true;
}

int describe(const edgestamp_param* params, size_t count, uint32_t, edgestamp_card_properties* p,
             char* error, size_t size) {
  Settings s;
  if (!parse(params, count, s, error, size)) return 1;
  *p = edgestamp_card_properties{};
  p->axis_count = 1;
  p->counter_bits = 32;
  p->timestamp_bits = 32;
  p->fifo_depth = 64;
  p->flags = EDGESTAMP_CARD_HAS_TRUTH;
  p->clock_hz = kClockHz;
  p->rate_hz = s.rate_hz;
  p->counts_per_rev = 4 * s.lines;
  return 0;
}

edgestamp_card* open(const edgestamp_param* params, size_t count, char* error, size_t size) {
  Settings s;
  if (!parse(params, count, s, error, size)) return nullptr;
  return reinterpret_cast<edgestamp_card*>(new (std::nothrow) Card{s});
}

void close(edgestamp_card* card) { delete reinterpret_cast<Card*>(card); }

// Real-time code: no allocation, bounded work (at most fifo_depth events per call; the rest
// are counted as lost, as a hardware FIFO would).
int read(edgestamp_card* handle, uint64_t, edgestamp_card_sample* axes, uint32_t axis_count,
         char* error, size_t size) {
  if (axis_count != 1) {
    if (error != nullptr && size > 0) std::snprintf(error, size, "read: one axis only");
    return EDGESTAMP_CARD_READ_ERROR;
  }
  Card& card = *reinterpret_cast<Card*>(handle);
  const Settings& s = card.settings;
  const double counts_per_s = s.velocity_rad_s * 4 * s.lines / kTwoPi;
  const double t_s = static_cast<double>(card.sample) / s.rate_hz;
  const long long target = static_cast<long long>(std::floor(counts_per_s * t_s));
  edgestamp_card_sample& out = axes[0];
  const int step = target >= card.count ? 1 : -1;
  long long crossed = 0;
  out.event_count = 0;
  while (card.count != target) {
    // Moving up, edge c is crossed when the position reaches c; moving down, when it leaves c.
    const long long edge = step > 0 ? card.count + 1 : card.count;
    card.count += step;
    ++crossed;
    const double edge_t_s = static_cast<double>(edge) / counts_per_s;
    if (out.event_count < out.event_capacity) {
      out.events[out.event_count++] = {
          static_cast<uint32_t>(static_cast<unsigned long long>(std::ceil(edge_t_s * kClockHz))),
          static_cast<uint32_t>(card.count)};
    } else {  // keep the newest, as a FIFO that overwrites its oldest entry
      std::memmove(out.events, out.events + 1, (out.event_capacity - 1) * sizeof *out.events);
      out.events[out.event_capacity - 1] = {
          static_cast<uint32_t>(static_cast<unsigned long long>(std::ceil(edge_t_s * kClockHz))),
          static_cast<uint32_t>(card.count)};
    }
  }
  out.overflow_count = static_cast<uint32_t>(crossed - out.event_count);
  out.sample_ticks = static_cast<uint32_t>(static_cast<unsigned long long>(t_s * kClockHz));
  out.sample_count = static_cast<uint32_t>(card.count);
  out.flags = 0;
  out.has_truth = 1;
  out.truth_position_rad = s.velocity_rad_s * t_s;
  out.truth_velocity_rad_s = s.velocity_rad_s;
  out.truth_acceleration_rad_s2 = 0;
  ++card.sample;
  return EDGESTAMP_CARD_READ_SAMPLE;
}

const edgestamp_card_descriptor kDescriptor = {
    EDGESTAMP_CARD_ABI_VERSION,
    sizeof(edgestamp_card_descriptor),
    sizeof(edgestamp_card_properties),
    sizeof(edgestamp_card_sample),
    sizeof(edgestamp_card_event),
    sizeof(edgestamp_param),
    "constant_speed_card",
    "1.0",
    "lines           500   1..1e6       encoder lines (x4: 4 * lines counts per revolution)\n"
    "velocity_rad_s  3.0   -1e4..1e4    the constant speed\n"
    "rate_hz         1000  1..1e5       controller sample rate\n",
    describe,
    open,
    close,
    read,
    nullptr,
};

}  // namespace

EDGESTAMP_CARD_EXPORT const edgestamp_card_descriptor* edgestamp_card_v1(void) {
  return &kDescriptor;
}
