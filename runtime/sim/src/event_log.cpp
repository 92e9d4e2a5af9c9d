#include "edgestamp/sim/event_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_for_writing(const std::string& path) {
  FilePtr file(std::fopen(path.c_str(), "w"));
  if (!file) throw Error(path + ": cannot write: " + std::strerror(errno));
  return file;
}

void finish(FilePtr file, const std::string& path) {
  const bool failed = std::ferror(file.get()) != 0;
  if (std::fclose(file.release()) != 0 || failed) throw Error(path + ": write failed");
}

}  // namespace

RecordedLog record_event_log(CounterCard& card, const std::string& events_path,
                             const std::string& truth_path) {
  const CardProperties& properties = card.properties();
  RecordedLog log;
  log.replay.events_path = events_path;
  log.replay.clock_hz = properties.clock_hz;
  log.replay.counter_bits = properties.widths.counter_bits;
  log.replay.timestamp_bits = properties.widths.timestamp_bits;
  log.replay.counts_per_rev = properties.counts_per_rev;
  log.replay.rate_hz = properties.rate_hz;

  FilePtr events = open_for_writing(events_path);
  std::fprintf(events.get(), "ticks,count\n");
  FilePtr truth;
  if (!truth_path.empty()) {
    truth = open_for_writing(truth_path);
    std::fprintf(truth.get(), "t,position,velocity,acceleration\n");
  }

  RawBatch batch;
  bool has_truth = true;
  while (card.next(batch)) {
    if (batch.sample_flags != 0) {
      throw Error("a card with hardware skip delivers register files, not an event log");
    }
    if (batch.overflow_count > 0) {
      throw Error("sample " + std::to_string(batch.sequence) + ": the card's FIFO dropped " +
                  std::to_string(batch.overflow_count) +
                  " events; raise card.fifo_depth to record a complete log");
    }
    if (batch.sequence == 0) {
      log.replay.first_sample_ticks = batch.sample_ticks_raw;
      // The counter before sample 0's events: the count of its first event's predecessor
      // is unknown, so record from a first sample without events or use its own count.
      log.replay.initial_count =
          batch.events.empty() ? batch.sample_count_raw : batch.events.front().count;
      log.replay.initial_position_rad = properties.initial_position_rad;
    }
    for (const RawEvent& e : batch.events) {
      std::fprintf(events.get(), "%llu,%llu\n", static_cast<unsigned long long>(e.ticks),
                   static_cast<unsigned long long>(e.count));
      ++log.events;
    }
    has_truth = has_truth && batch.truth.has_value();
    if (truth && has_truth) {
      const TruthSample& t = *batch.truth;
      // %.17g round-trips doubles exactly.
      std::fprintf(truth.get(), "%.17g,%.17g,%.17g,%.17g\n", batch.t_s, t.position_rad,
                   t.velocity_rad_s, t.acceleration_rad_s2);
    }
    ++log.replay.samples;
  }
  finish(std::move(events), events_path);
  if (truth) {
    finish(std::move(truth), truth_path);
    if (!has_truth) throw Error(truth_path + ": the card has no truth to record");
    log.replay.truth_path = truth_path;
  }
  return log;
}

}  // namespace edgestamp
