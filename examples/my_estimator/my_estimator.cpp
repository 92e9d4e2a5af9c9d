// A third-party estimator plugin: the moving average of the naive velocity over the last
// `window` controller samples. It needs nothing of edgestamp but the C ABI header, and builds
// with the package's CMake function or with a plain compiler and pkg-config (README.md).
//
// What every plugin must keep (docs/plugins.md): update() allocates nothing, takes no lock,
// throws nothing and does bounded work (here at most kMaxWindow additions); every estimate is
// finite, and whatever is wrong with the input is said in its status bits.
#include <edgestamp/plugin_abi.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {

// The ring buffer is a fixed array inside the instance: created once, never resized.
constexpr std::uint32_t kMaxWindow = 256;
constexpr std::uint32_t kDefaultWindow = 8;

struct MovingAverage {
  edgestamp_axis axis{};
  std::uint32_t window = kDefaultWindow;
  double velocities[kMaxWindow] = {};  // the last `filled` naive velocities, a ring
  std::uint32_t filled = 0;
  std::uint32_t next = 0;
  bool have_previous = false;
  std::int64_t previous_ticks = 0;
  std::int64_t previous_count = 0;
  double previous_average = 0.0;
  bool have_average = false;
  edgestamp_estimate last{};  // repeated (not VALID) when a sample cannot be used
};

void write_error(char* error, std::size_t size, const char* text) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s", text);
}

// The decoder hands out unwrapped 64-bit values; the difference is taken modulo 2^64 so that
// even hostile values cannot overflow a signed subtraction.
std::int64_t difference(std::int64_t a, std::int64_t b) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b));
}

// `window`: an integer in 1..kMaxWindow, written in full ("8", not "8x" or "8.5").
bool parse_window(const char* text, std::uint32_t& window, char* error, std::size_t size) {
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno != 0 || value < 1 || value > long{kMaxWindow}) {
    char message[160];
    std::snprintf(message, sizeof message, "key 'window' = '%.40s': must be an integer in 1..%u",
                  text, kMaxWindow);
    write_error(error, size, message);
    return false;
  }
  window = static_cast<std::uint32_t>(value);
  return true;
}

edgestamp_estimator* create(const char* strategy, const edgestamp_axis* axis,
                            const edgestamp_param* params, std::size_t param_count, char* error,
                            std::size_t error_size) {
  if (strategy == nullptr || axis == nullptr || (params == nullptr && param_count > 0)) {
    write_error(error, error_size, "create() called with a null argument");
    return nullptr;
  }
  if (std::strcmp(strategy, "moving_average") != 0) {
    write_error(error, error_size, "unknown strategy (this plugin offers: moving_average)");
    return nullptr;
  }
  if (!(std::isfinite(axis->clock_hz) && axis->clock_hz > 0.0 &&
        std::isfinite(axis->rad_per_count) && axis->rad_per_count > 0.0)) {
    write_error(error, error_size, "the axis needs a positive clock_hz and rad_per_count");
    return nullptr;
  }
  std::uint32_t window = kDefaultWindow;
  for (std::size_t i = 0; i < param_count; ++i) {
    const char* key = params[i].key != nullptr ? params[i].key : "";
    const char* value = params[i].value != nullptr ? params[i].value : "";
    if (std::strcmp(key, "window") == 0) {
      if (!parse_window(value, window, error, error_size)) return nullptr;
    } else {
      char message[160];
      std::snprintf(message, sizeof message, "unknown key '%.40s' (moving_average takes: window)",
                    key);
      write_error(error, error_size, message);
      return nullptr;
    }
  }
  auto* instance = new (std::nothrow) MovingAverage;
  if (instance == nullptr) {
    write_error(error, error_size, "out of memory");
    return nullptr;
  }
  instance->axis = *axis;
  instance->window = window;
  return reinterpret_cast<edgestamp_estimator*>(instance);
}

MovingAverage* as_average(edgestamp_estimator* handle) {
  return reinterpret_cast<MovingAverage*>(handle);
}

void destroy(edgestamp_estimator* handle) { delete as_average(handle); }

void reset(edgestamp_estimator* handle) {
  if (handle == nullptr) return;
  MovingAverage& m = *as_average(handle);
  const edgestamp_axis axis = m.axis;
  const std::uint32_t window = m.window;
  m = MovingAverage{};
  m.axis = axis;
  m.window = window;
}

// The last estimate again, flagged: the host sees that nothing new could be trusted.
void repeat_last(const MovingAverage& m, std::uint32_t status, edgestamp_estimate* estimate) {
  *estimate = m.last;
  estimate->status = status;
  estimate->events_used = 0;
  estimate->events_rejected = 0;
}

void update(edgestamp_estimator* handle, const edgestamp_sample* sample,
            edgestamp_estimate* estimate) {
  if (estimate == nullptr) return;
  if (handle == nullptr || sample == nullptr) {
    *estimate = edgestamp_estimate{};
    estimate->status = EDGESTAMP_STATUS_BAD_INPUT;
    return;
  }
  MovingAverage& m = *as_average(handle);
  const std::int64_t ticks = difference(sample->sample_ticks, m.previous_ticks);
  if (m.have_previous && ticks <= 0) {  // time did not advance: no interval to divide by
    repeat_last(m, EDGESTAMP_STATUS_BAD_INPUT, estimate);
    return;
  }
  std::uint32_t status = EDGESTAMP_STATUS_VALID;
  if (sample->overflow_count > 0) status |= EDGESTAMP_STATUS_EVENTS_LOST;
  edgestamp_estimate out{};
  out.position = static_cast<double>(sample->sample_count) * m.axis.rad_per_count;
  if (m.have_previous) {
    const double period_s = static_cast<double>(ticks) / m.axis.clock_hz;
    const double moved = static_cast<double>(difference(sample->sample_count, m.previous_count));
    m.velocities[m.next] = moved * m.axis.rad_per_count / period_s;
    m.next = (m.next + 1) % m.window;
    if (m.filled < m.window) ++m.filled;
    double sum = 0.0;  // summed afresh: a running sum would drift over hours of samples
    for (std::uint32_t i = 0; i < m.filled; ++i) sum += m.velocities[i];
    out.velocity = sum / static_cast<double>(m.filled);
    if (m.have_average) out.acceleration = (out.velocity - m.previous_average) / period_s;
    m.previous_average = out.velocity;
    m.have_average = true;
  }
  if (m.filled < m.window) status |= EDGESTAMP_STATUS_WARMING_UP;
  m.have_previous = true;
  m.previous_ticks = sample->sample_ticks;
  m.previous_count = sample->sample_count;
  // Extreme but legal scales can overflow: never hand a controller inf or NaN.
  if (!std::isfinite(out.position) || !std::isfinite(out.velocity) ||
      !std::isfinite(out.acceleration)) {
    repeat_last(m, EDGESTAMP_STATUS_BAD_INPUT, estimate);
    return;
  }
  out.status = status;
  m.last = out;
  *estimate = out;
}

const edgestamp_strategy_info kStrategies[] = {
    {"moving_average", "moving average of the naive velocity over the last `window` samples",
     "window  8  1..256  samples averaged (a longer window: less noise, more lag)\n"},
};

}  // namespace

EDGESTAMP_PLUGIN_EXPORT const edgestamp_plugin_descriptor* edgestamp_plugin_v2(void) {
  static const edgestamp_plugin_descriptor descriptor = {
      EDGESTAMP_ABI_VERSION,
      sizeof(edgestamp_plugin_descriptor),
      sizeof(edgestamp_event),
      sizeof(edgestamp_sample),
      sizeof(edgestamp_estimate),
      sizeof(edgestamp_axis),
      sizeof(edgestamp_param),
      static_cast<std::uint32_t>(sizeof kStrategies / sizeof kStrategies[0]),
      "my_estimator",
      "1.0.0",
      kStrategies,
      create,
      destroy,
      reset,
      update,
      nullptr,  // get_state: it learns nothing
      nullptr,  // set_state
  };
  return &descriptor;
}
