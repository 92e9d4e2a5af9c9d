#include "edgestamp/sim/replay_card.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "edgestamp/core/csv_reader.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

// Shortest text that reads back as the same double, so a message shows the value as given;
// whole numbers in plain digits, since "1e+05 ticks" reads worse than "100000 ticks".
std::string number(double value) {
  char buffer[64];
  const bool whole = std::fabs(value) < 1e15 && value == std::trunc(value);
  const auto result =
      whole ? std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed)
            : std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string plural(std::uint64_t n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

void check_positive(const char* key, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(std::string("card.") + key + " = " + number(value) + ": must be finite and > 0");
  }
}

// Called for every row read, before the row is kept.
void check_rows(const CsvReader& reader, const CsvRow& row, std::uint64_t max_rows) {
  if (reader.rows() > max_rows) {
    throw reader.error(row.line, "more than " + std::to_string(max_rows) +
                                     " rows: a replay reads at most that many (24 bytes each "
                                     "in memory); split the log");
  }
}

void check_fits(const char* key, std::uint64_t value, unsigned bits) {
  if ((value & ~register_mask(bits)) != 0) {
    throw Error(std::string("card.") + key + " = " + std::to_string(value) + " does not fit in " +
                std::to_string(bits) + " bits");
  }
}

std::uint64_t ticks_per_sample(const ReplaySettings& s) {
  const double ratio = s.clock_hz / s.rate_hz;
  const double whole = std::round(ratio);
  if (!std::isfinite(ratio) || whole < 1.0 || std::fabs(ratio - whole) > 1e-9 * ratio) {
    throw Error("card.clock_hz / card.rate_hz = " + number(ratio) +
                ": must be a whole number (at least 1) of clock ticks per controller sample");
  }
  // The decoder unwraps one sample from the previous by the unsigned modular difference, so
  // a period of a full wrap or more would silently decode as a shorter one.
  if (whole >= std::ldexp(1.0, static_cast<int>(s.timestamp_bits))) {
    throw Error("card.clock_hz / card.rate_hz = " + number(whole) +
                " ticks per sample: must be less than one wrap of the " +
                std::to_string(s.timestamp_bits) + "-bit time stamp register");
  }
  return static_cast<std::uint64_t>(whole);
}

}  // namespace

ReplayCard::ReplayCard(const ReplaySettings& settings)
    : first_sample_ticks_(settings.first_sample_ticks), fifo_depth_(settings.fifo_depth) {
  check_positive("clock_hz", settings.clock_hz);
  check_positive("rate_hz", settings.rate_hz);
  check_positive("counts_per_rev", settings.counts_per_rev);
  properties_.widths = RegisterWidths{settings.counter_bits, settings.timestamp_bits};
  validate(properties_.widths);
  if (!std::isfinite(settings.initial_position_rad)) {
    throw Error("card.initial_position_rad = " + number(settings.initial_position_rad) +
                ": must be finite");
  }
  check_fits("first_sample_ticks", settings.first_sample_ticks, settings.timestamp_bits);
  check_fits("initial_count", settings.initial_count, settings.counter_bits);
  if (settings.events_path.empty()) throw Error("card.events: no event log path given");
  ticks_per_sample_ = ticks_per_sample(settings);
  properties_.clock_hz = settings.clock_hz;
  properties_.rate_hz = settings.rate_hz;
  properties_.counts_per_rev = settings.counts_per_rev;

  read_events(settings);
  if (!settings.truth_path.empty()) read_truth(settings.truth_path, settings.max_rows);

  // The configured position belongs to initial_count, but consumers take it as the position
  // of sample 0's counter reading; walk the counter through sample 0's events to get there.
  // Summed in uint64 so no log, however absurd, overflows int64 (modular, as in the decoder).
  std::uint64_t counts_moved = 0;
  std::uint64_t previous_count = settings.initial_count;
  for (std::size_t i = 0; i < events_.size() && event_sample_[i] == 0; ++i) {
    counts_moved += static_cast<std::uint64_t>(
        sign_extend(events_[i].count - previous_count, settings.counter_bits));
    previous_count = events_[i].count;
  }
  properties_.initial_position_rad =
      settings.initial_position_rad + static_cast<double>(static_cast<std::int64_t>(counts_moved)) *
                                          2.0 * std::numbers::pi / settings.counts_per_rev;
  count_raw_ = settings.initial_count;
  // Unlimited (fifo_depth 0) still has a bound, the busiest sample of the log, which sizes
  // the buffers of whoever reads this card (a driver's host).
  std::size_t busiest = 0;
  for (std::size_t i = 0, run = 0; i < events_.size(); ++i) {
    run = i > 0 && event_sample_[i] == event_sample_[i - 1] ? run + 1 : 1;
    busiest = std::max(busiest, run);
  }
  properties_.fifo_depth = fifo_depth_ > 0 ? fifo_depth_ : std::max<std::size_t>(busiest, 1);
}

void ReplayCard::read_events(const ReplaySettings& settings) {
  CsvReader reader(settings.events_path, {"ticks", "count"});
  const unsigned bits = settings.timestamp_bits;
  const std::uint64_t mask = register_mask(bits);
  const std::uint64_t half_range = (mask >> 1) + 1;
  constexpr auto kMaxOffset = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

  CsvRow row;
  bool first = true;
  std::uint64_t previous_ticks = 0;
  std::int64_t offset_ticks = 0;  // unwrapped, relative to sample 0
  std::uint64_t last_sample = 0;
  while (reader.next(row)) {
    check_rows(reader, row, settings.max_rows);
    const std::uint64_t ticks = reader.parse_uint64(row, 0, bits);
    const std::uint64_t count = reader.parse_uint64(row, 1, settings.counter_bits);
    if (first) {
      offset_ticks = sign_extend(ticks - settings.first_sample_ticks, bits);
    } else {
      const std::uint64_t step = (ticks - previous_ticks) & mask;
      if (step > half_range) {
        throw reader.error(
            row.line, "ticks go backwards or jump by more than half the register range (" +
                          std::to_string(previous_ticks) + " to " + std::to_string(ticks) + ")");
      }
      // Only reachable with 64-bit time stamps; the modular sums are exact below the check.
      if (step > kMaxOffset - static_cast<std::uint64_t>(offset_ticks)) {
        throw reader.error(row.line, "the log spans more than 2^63 ticks");
      }
      offset_ticks = static_cast<std::int64_t>(static_cast<std::uint64_t>(offset_ticks) + step);
    }
    first = false;
    previous_ticks = ticks;

    // Sample k is at offset k * P and takes the events in (offset (k-1) * P, offset k * P].
    std::uint64_t sample = 0;
    if (offset_ticks > 0) {
      const auto offset = static_cast<std::uint64_t>(offset_ticks);
      sample = offset / ticks_per_sample_ + (offset % ticks_per_sample_ != 0 ? 1 : 0);
    }
    last_sample = sample;
    // Events after the last replayed sample are still read, so the whole file is validated.
    if (settings.samples == 0 || sample < settings.samples) {
      events_.push_back(RawEvent{ticks, count});
      event_sample_.push_back(sample);
    }
  }

  if (settings.samples != 0) {
    samples_ = settings.samples;
  } else if (first) {
    throw reader.error(0,
                       "no events, so card.samples = 0 (replay through the last event) "
                       "replays nothing; set card.samples");
  } else {
    samples_ = last_sample + 1;
  }
}

void ReplayCard::read_truth(const std::string& path, std::uint64_t max_rows) {
  CsvReader reader(path, {"t", "position", "velocity", "acceleration"});
  const double rate_hz = properties_.rate_hz;
  CsvRow row;
  std::uint64_t k = 0;
  while (reader.next(row)) {
    check_rows(reader, row, max_rows);
    const double t_s = reader.parse_double(row, 0);
    const TruthSample truth{reader.parse_double(row, 1), reader.parse_double(row, 2),
                            reader.parse_double(row, 3)};
    const double expected_s = static_cast<double>(k) / rate_hz;
    // Half a period either side still names one sample unambiguously; more means rows are
    // missing, duplicated or recorded at another rate.
    if (!(std::fabs(t_s - expected_s) < 0.5 / rate_hz)) {
      throw reader.error(row.line, "t = " + number(t_s) + " s, expected " + number(expected_s) +
                                       " s (sample " + std::to_string(k) +
                                       ") within half a sample period");
    }
    if (k < samples_) truth_.push_back(truth);
    ++k;
  }
  if (k < samples_) {
    throw reader.error(0,
                       plural(k, "row") + ", but " + plural(samples_, "sample") + " are replayed");
  }
}

bool ReplayCard::next(RawBatch& batch) {
  if (next_sample_ >= samples_) return false;
  const std::uint64_t k = next_sample_++;

  std::size_t end = next_event_;
  while (end < events_.size() && event_sample_[end] == k) ++end;
  const std::size_t arrived = end - next_event_;
  const std::size_t kept = fifo_depth_ > 0 ? std::min(arrived, fifo_depth_) : arrived;
  batch.events.assign(events_.data() + (end - kept), events_.data() + end);
  batch.overflow_count = static_cast<std::uint32_t>(
      std::min<std::size_t>(arrived - kept, std::numeric_limits<std::uint32_t>::max()));
  if (arrived > 0) count_raw_ = events_[end - 1].count;
  next_event_ = end;

  batch.sequence = k;
  batch.t_s = static_cast<double>(k) / properties_.rate_hz;
  batch.sample_ticks_raw = (first_sample_ticks_ + k * ticks_per_sample_) &
                           register_mask(properties_.widths.timestamp_bits);
  batch.sample_count_raw = count_raw_;
  if (truth_.empty()) {
    batch.truth.reset();
  } else {
    batch.truth = truth_[k];
  }
  return true;
}

}  // namespace edgestamp
