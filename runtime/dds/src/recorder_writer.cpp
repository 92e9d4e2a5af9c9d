// RecordingWriter: batches into segments and their CSV files (the metadata is in
// recorder_metadata.cpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <numbers>

#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/recorder.hpp"
#include "recorder_files.hpp"

namespace edgestamp {

namespace {

// Truth samples kept while their batch has not arrived, per axis: the two topics are read by
// two readers, so one may run a little ahead of the other, never by seconds.
constexpr std::size_t kMaxPendingTruth = 4096;

// Stand-in rows for the events one sample's FIFO lost (below): a sample that lost more is
// counted as not replayed rather than written as that many rows.
constexpr std::uint64_t kMaxStandInsPerSample = 100000;

bool valid_bits(unsigned bits) { return bits == 16 || bits == 32 || bits == 64; }
bool positive(double value) { return std::isfinite(value) && value > 0.0; }

// Why a replay cannot hold `b`, or empty. The replay card refuses what is checked here, so
// such a batch in a log would make the whole recording unreadable.
std::string replay_problem(const WireBatch& b) {
  if (b.flags != 0) return "a register file (hardware skip), not events";
  if (!valid_bits(b.counter_bits) || !valid_bits(b.timestamp_bits)) return "register widths";
  if (!positive(b.clock_hz) || !positive(b.rate_hz) || !positive(b.counts_per_rev)) {
    return "clock, rate or resolution not finite and > 0";
  }
  if (!std::isfinite(b.initial_position_rad)) return "initial position not finite";
  const double ratio = b.clock_hz / b.rate_hz;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::fabs(ratio - whole) > 1e-9 * ratio ||
      whole >= std::ldexp(1.0, static_cast<int>(b.timestamp_bits))) {
    return "clock_hz / rate_hz not a whole number of ticks within one wrap";
  }
  if (b.event_count > b.event_capacity) return "more events than a batch holds";
  const std::uint64_t ticks_mask = register_mask(b.timestamp_bits);
  const std::uint64_t count_mask = register_mask(b.counter_bits);
  if ((b.sample_ticks & ~ticks_mask) != 0 || (b.sample_count & ~count_mask) != 0) {
    return "a register wider than its width";
  }
  for (std::size_t i = 0; i < b.event_count; ++i) {
    if ((b.events[i].ticks() & ~ticks_mask) != 0 || (b.events[i].count() & ~count_mask) != 0) {
      return "an event register wider than its width";
    }
  }
  return {};
}

std::uint64_t ticks_per_sample(const CardProperties& card) {
  return static_cast<std::uint64_t>(std::llround(card.clock_hz / card.rate_hz));
}

CardProperties properties_of(const WireBatch& b) {
  CardProperties card;
  card.clock_hz = b.clock_hz;
  card.rate_hz = b.rate_hz;
  card.counts_per_rev = b.counts_per_rev;
  card.widths = RegisterWidths{b.counter_bits, b.timestamp_bits};
  card.initial_position_rad = b.initial_position_rad;
  return card;
}

bool same_card(const CardProperties& a, const WireBatch& b) {
  return a.clock_hz == b.clock_hz && a.rate_hz == b.rate_hz &&
         a.counts_per_rev == b.counts_per_rev && a.widths.counter_bits == b.counter_bits &&
         a.widths.timestamp_bits == b.timestamp_bits;
}

// Whether the events of `b` follow each other (and `last`, when `has_last`) as the replay
// unwraps them: each step less than half the time-stamp register range.
bool events_in_order(const WireBatch& b, bool has_last, std::uint64_t last) {
  const std::uint64_t mask = register_mask(b.timestamp_bits);
  const std::uint64_t half_range = (mask >> 1) + 1;
  for (std::size_t i = 0; i < b.event_count; ++i) {
    const std::uint64_t ticks = b.events[i].ticks();
    if (has_last && ((ticks - last) & mask) > half_range) return false;
    has_last = true;
    last = ticks;
  }
  return true;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

long long steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string prepare_recording_dir(const std::string& out) {
  namespace fs = std::filesystem;
  if (out.empty()) throw Error("--out: give a directory for the recording");
  std::error_code ec;
  const fs::path dir = fs::absolute(out, ec).lexically_normal();
  if (ec) throw Error("--out " + out + ": " + ec.message());
  const fs::file_status status = fs::status(dir, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) {
      throw Error("--out " + out + ": exists and is not a directory; give a new or empty one");
    }
    if (!fs::is_empty(dir, ec) || ec) {
      throw Error("--out " + out +
                  ": exists and is not empty; a recording is written into a new or empty "
                  "directory, never over another");
    }
  } else if (!fs::create_directories(dir, ec) || ec) {
    throw Error("--out " + out + ": cannot create the directory: " +
                (ec ? ec.message() : std::string("unknown error")));
  }
  // Writable: a probe file, removed again (access() would not see a read-only mount).
  const std::string probe = (dir / ".edgestamp_record_probe").string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error("--out " + out + ": cannot write into the directory: " + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
  return dir.string();
}

RecordingWriter::RecordingWriter(RecordOptions options)
    : options_(std::move(options)), started_utc_(utc_now()), started_ns_(steady_ns()) {}

RecordingWriter::~RecordingWriter() = default;

double RecordingWriter::elapsed_s() const {
  return static_cast<double>(steady_ns() - started_ns_) * 1e-9;
}

bool RecordingWriter::wanted(std::uint32_t id) const {
  if (options_.axes.empty()) return true;
  for (const std::uint32_t a : options_.axes) {
    if (a == id) return true;
  }
  return false;
}

RecordedAxis& RecordingWriter::axis(std::uint32_t id) {
  RecordedAxis& a = axes_[id];
  a.id = id;
  return a;
}

RecordingWriter::OpenFile& RecordingWriter::file(const std::string& relative) {
  auto& slot = files_[relative];
  if (!slot) slot = std::make_unique<OpenFile>(options_.out_dir, relative);
  return *slot;
}

bool RecordingWriter::continues(const RecordedAxis& a, const WireBatch& b) const {
  if (!a.open || a.segments.empty()) return false;
  const RecordedSegment& s = a.segments.back();
  if (b.sequence_number != a.last_sequence + 1 || !same_card(s.card, b) ||
      b.initial_position_rad != a.first_position_rad) {
    return false;
  }
  // The replay's sample k is at first_sample_ticks + k * ticks per sample, exactly.
  const std::uint64_t expected = (s.first_sample_ticks + s.samples * ticks_per_sample(s.card)) &
                                 register_mask(s.card.widths.timestamp_bits);
  return b.sample_ticks == expected && events_in_order(b, s.has_event, s.last_event_ticks);
}

void RecordingWriter::start_segment(RecordedAxis& a, const WireBatch& b) {
  RecordedSegment s;
  const std::string axis_dir = "axis" + std::to_string(a.id);
  // axis<N>, then axis<N>_from<SEQ> after a gap; a restarted card's run R: axis<N>_run<R>...
  const bool run_start = a.segments.empty() || a.segments.back().run != a.runs;
  std::string suffix = a.runs == 1 ? "" : "run" + std::to_string(a.runs);
  if (!run_start) {
    suffix += (suffix.empty() ? "" : "_") + std::string("from") + std::to_string(b.sequence_number);
  }
  s.run = a.runs;
  s.scenario = axis_dir + (suffix.empty() ? "" : "_" + suffix);
  s.events_file = axis_dir + "/events" + (suffix.empty() ? "" : "_" + suffix) + ".csv";
  s.truth_file = axis_dir + "/truth" + (suffix.empty() ? "" : "_" + suffix) + ".csv";
  s.first_sequence = b.sequence_number;
  s.card = properties_of(b);
  const bool new_card = run_start || !same_card(a.segments.back().card, b) ||
                        b.initial_position_rad != a.first_position_rad;
  if (new_card) {
    // The wire's initial_position_rad is the position of the count at the card's sequence 0:
    // that of this sample only when the recording starts there (recording.yaml says so).
    a.first_position_rad = b.initial_position_rad;
    a.rad_per_count = 2.0 * std::numbers::pi / b.counts_per_rev;
    a.displacement = 0;
  } else {
    // After a gap: carried over by the counter's own step, as the host does.
    s.card.initial_position_rad =
        a.first_position_rad + static_cast<double>(a.displacement) * a.rad_per_count;
  }
  s.first_sample_ticks = b.sample_ticks;
  s.initial_count = b.sample_count;
  file(s.events_file).append("ticks,count\n");
  a.segments.push_back(std::move(s));
  a.open = true;
}

void RecordingWriter::add_batch(const WireBatch& b) {
  if (!wanted(b.axis)) return;
  RecordedAxis& a = axis(b.axis);
  if (a.started && b.sequence_number == 0 && a.last_sequence > 0) {
    // A card counts from 0 when it starts: a restarted card, a new run (as for the host).
    // Its batches go to new scenarios; the old ones take no more truth.
    ++a.runs;
    a.open = false;
    a.started = false;
    for (RecordedSegment& old : a.segments) old.truth_closed = true;
    pending_truth_[a.id].clear();
  }
  if (a.started && b.sequence_number <= a.last_sequence) {
    ++a.repeated;  // a duplicate or a reordered batch: not recorded
    return;
  }
  if (!a.started) {
    if (a.runs == 1) a.first_sequence = b.sequence_number;
  } else if (b.sequence_number > a.last_sequence + 1) {
    const RecordedGap gap{a.last_sequence + 1, b.sequence_number - 1};
    ++a.gap_count;
    a.missing += gap.last - gap.first + 1;
    if (a.gaps.size() < kMaxListedGaps) a.gaps.push_back(gap);
  }
  const std::string problem = replay_problem(b);
  const bool continued = problem.empty() && continues(a, b);
  const bool step_known = a.started && !a.segments.empty();
  a.started = true;
  if (!problem.empty()) {
    ++a.refused;
    if (b.flags != 0) ++a.register_files;
    a.open = false;
    a.last_sequence = b.sequence_number;
    return;
  }
  const std::uint64_t previous_count = a.last_count;
  if (step_known && b.counter_bits == a.segments.back().card.widths.counter_bits) {
    a.displacement += sign_extend(b.sample_count - a.last_count, b.counter_bits);
  }
  a.last_count = b.sample_count;
  if (!continued) {
    const bool gap = b.sequence_number != a.last_sequence + 1;
    if (a.open && !gap) ++a.card_changes;
    if (!events_in_order(b, false, 0)) {
      ++a.refused;  // its own events out of order: no replay can read them
      a.open = false;
      a.last_sequence = b.sequence_number;
      return;
    }
    if (a.segments.size() >= kMaxSegments) {
      ++a.not_recorded;  // a stream that breaks this often is not worth more scenarios
      a.open = false;
      a.last_sequence = b.sequence_number;
      return;
    }
    start_segment(a, b);
  }
  a.last_sequence = b.sequence_number;

  RecordedSegment& s = a.segments.back();
  const std::uint64_t k = s.samples;
  const std::uint64_t mask = register_mask(b.timestamp_bits);
  const auto period = ticks_per_sample(s.card);
  OpenFile& events = file(s.events_file);
  char row[48];
  const auto write_event = [&](std::uint64_t ticks, std::uint64_t count) {
    // Where the replay puts this event: as ReplayCard::read_events unwraps and bins it.
    if (!s.has_event) {
      s.event_offset = sign_extend(ticks - s.first_sample_ticks, b.timestamp_bits);
    } else {
      s.event_offset += static_cast<std::int64_t>((ticks - s.last_event_ticks) & mask);
    }
    s.has_event = true;
    s.last_event_ticks = ticks;
    std::uint64_t sample = 0;
    if (s.event_offset > 0) {
      const auto offset = static_cast<std::uint64_t>(s.event_offset);
      sample = offset / period + (offset % period != 0 ? 1 : 0);
    }
    if (sample != k) ++a.misbinned_events;
    const int n =
        std::snprintf(row, sizeof row, "%llu,%llu\n", static_cast<unsigned long long>(ticks),
                      static_cast<unsigned long long>(count));
    events.append(row, static_cast<std::size_t>(n));
  };
  // FIFO overflow: the card kept its newest `depth` events and counted the rest. The log
  // gets one stand-in row per lost event (the first kept event's registers) before the kept
  // ones; the replay, with card.fifo_depth = depth, drops exactly those again and reports
  // the same overflow_count, so its estimates are the host's (EVENTS_LOST included).
  std::uint64_t stand_ins = 0;
  if (b.overflow_count > 0) {
    ++a.overflow_batches;
    a.events_lost += b.overflow_count;
    if (s.fifo_depth == 0) s.fifo_depth = a.fifo_depth != 0 ? a.fifo_depth : b.event_count;
    if (a.fifo_depth == 0) a.fifo_depth = s.fifo_depth;
    if (b.event_count > 0 && b.event_count == s.fifo_depth &&
        b.overflow_count <= kMaxStandInsPerSample) {
      stand_ins = b.overflow_count;
    } else {
      ++a.overflow_not_replayed;
    }
  }
  for (std::uint64_t i = 0; i < stand_ins; ++i) {
    write_event(b.events[0].ticks(), b.events[0].count());
  }
  s.stand_in_rows += stand_ins;
  for (std::size_t i = 0; i < b.event_count; ++i) {
    write_event(b.events[i].ticks(), b.events[i].count());
  }
  const bool consistent = b.event_count > 0 ? b.events[b.event_count - 1].count() == b.sample_count
                                            : k == 0 || b.sample_count == previous_count;
  if (!consistent) ++a.count_mismatches;
  ++s.samples;
  s.events += b.event_count;
  ++a.batches;
  a.events += b.event_count;
  events.end_sample();
  write_truth_in_order(a);
}

void RecordingWriter::add_truth(std::uint32_t id, std::uint64_t sequence, const TruthSample& t) {
  if (!wanted(id)) return;
  auto& pending = pending_truth_[id];
  pending[sequence] = t;
  if (pending.size() > kMaxPendingTruth) {
    pending.erase(pending.begin());  // its batch never came (a gap, or before the recording)
    ++truth_ignored_;
  }
  const auto it = axes_.find(id);
  if (it != axes_.end()) {
    ++it->second.truth_seen;
    write_truth_in_order(it->second);
  } else {
    ++axis(id).truth_seen;
  }
}

void RecordingWriter::write_truth_in_order(RecordedAxis& a) {
  auto& pending = pending_truth_[a.id];
  if (pending.empty()) return;
  char row[128];
  for (RecordedSegment& s : a.segments) {
    while (!s.truth_closed && s.truth_rows < s.samples) {
      const auto it = pending.find(s.first_sequence + s.truth_rows);
      if (it == pending.end()) break;
      OpenFile& truth = file(s.truth_file);
      if (s.truth_rows == 0) truth.append("t,position,velocity,acceleration\n");
      // t as the replay expects it (k / rate_hz, the same division); %.17g round-trips.
      const double t_s = static_cast<double>(s.truth_rows) / s.card.rate_hz;
      const int n =
          std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g\n", t_s, it->second.position_rad,
                        it->second.velocity_rad_s, it->second.acceleration_rad_s2);
      truth.append(row, static_cast<std::size_t>(n));
      truth.end_sample();
      pending.erase(it);
      ++s.truth_rows;
    }
  }
  // What no segment can take any more: older than the newest segment's next truth sample.
  const RecordedSegment* newest = a.segments.empty() ? nullptr : &a.segments.back();
  if (newest != nullptr) {
    const std::uint64_t next = newest->first_sequence + newest->truth_rows;
    while (!pending.empty() && pending.begin()->first < newest->first_sequence &&
           pending.begin()->first < next) {
      bool needed = false;
      for (const RecordedSegment& s : a.segments) {
        needed = needed ||
                 (!s.truth_closed && pending.begin()->first == s.first_sequence + s.truth_rows);
      }
      if (needed) break;
      pending.erase(pending.begin());
      ++truth_ignored_;
    }
  }
}

void RecordingWriter::flush(bool complete) {
  for (auto& [name, f] : files_) f->flush();
  for (auto& [id, a] : axes_) {
    for (RecordedSegment& s : a.segments) {
      s.flushed_samples = s.samples;
      s.flushed_truth = s.truth_rows;
    }
  }
  write_metadata(complete);
}

}  // namespace edgestamp
