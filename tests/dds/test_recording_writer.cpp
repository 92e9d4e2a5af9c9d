// RecordingWriter without DDS: what a recorder leaves behind when it is stopped between
// flushes, asked for some axes only, handed what a replay cannot hold, or refused a write.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/dds/recorder.hpp"
#include "expect_error.hpp"
#include "polling.hpp"
#include "recording_replay.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::replay;
using test::slurp;

// ---- RecordingWriter directly: what a recorder leaves behind, without DDS ----------------

struct SyntheticCard {
  std::array<msg::RawEvent, msg::MAX_BATCH_EVENTS> events{};
  // Sample k of axis `axis` at 20 MHz / 1 kHz: one edge 100 ticks before it, count k.
  WireBatch batch(std::uint32_t axis, std::uint64_t k, std::uint32_t flags = 0) {
    events[0].ticks(k * 20000 - 100);
    events[0].count(k);
    WireBatch b;
    b.axis = axis;
    b.sequence_number = k;
    b.sample_ticks = k * 20000;
    b.sample_count = k;
    b.clock_hz = 20e6;
    b.rate_hz = 1e3;
    b.counts_per_rev = 400;
    b.counter_bits = 32;
    b.timestamp_bits = 32;
    b.flags = flags;
    b.event_count = k == 0 ? 0 : 1;
    b.event_capacity = events.size();
    b.events = events.data();
    return b;
  }
};

RecordOptions options_for(const std::string& dir, std::vector<std::uint32_t> axes = {}) {
  RecordOptions o;
  o.out_dir = prepare_recording_dir(dir);
  o.axes = std::move(axes);
  o.source_config = "/nowhere/live.yaml";
  o.source = YAML::Load(
      "estimators:\n  - {name: naive, type: naive_difference}\n"
      "  - {name: ts, type: time_stamping, calibration_file: '/tmp/never_{axis}.csv'}\n");
  return o;
}

TEST(RecordingWriter, ARecorderStoppedBetweenFlushesLeavesARecordingThatReplaysToTheLastFlush) {
  const test::TempDir dir;
  const std::string out = (dir.path() / "rec").string();
  SyntheticCard card;
  {
    RecordingWriter writer(options_for(out));
    for (std::uint64_t k = 0; k < 300; ++k) {
      // Truth on its own reader: sometimes before its batch, sometimes after.
      const TruthSample truth{0.01 * static_cast<double>(k), 1.0, 0.0};
      if (k % 2 == 0) writer.add_truth(0, k, truth);
      writer.add_batch(card.batch(0, k));
      if (k % 2 == 1) writer.add_truth(0, k, truth);
    }
    writer.flush(false);
    for (std::uint64_t k = 300; k < 500; ++k) writer.add_batch(card.batch(0, k));
    // Killed here: never flushed again.
  }
  const YAML::Node metadata = YAML::LoadFile(out + "/recording.yaml");
  EXPECT_FALSE(metadata["complete"].as<bool>());
  EXPECT_EQ(metadata["calibration_files_dropped"].as<int>(), 1) << "a replay must not write it";
  const std::string events = slurp(out + "/axis0/events.csv");
  EXPECT_EQ(std::count(events.begin(), events.end(), '\n'), 1 + 299) << "header, a row a sample";
  EXPECT_EQ(events.back(), '\n') << "whole rows only";
  EXPECT_EQ(slurp(out + "/replay.yaml").find("calibration_file"), std::string::npos);
  const auto runs = replay(out + "/replay.yaml");
  ASSERT_EQ(runs.count("axis0"), 1u);
  EXPECT_EQ(runs.at("axis0").t_s.size(), 300u);
  EXPECT_TRUE(runs.at("axis0").has_reference);
  EXPECT_EQ(runs.at("axis0").events, 299u);
}

TEST(RecordingWriter,
     OnlyTheAskedAxesAreRecordedAndWhatAReplayCannotHoldIsCountedNotWrittenARestartIsARun) {
  const test::TempDir dir;
  const std::string out = (dir.path() / "rec").string();
  SyntheticCard card;
  RecordingWriter writer(options_for(out, {3}));
  for (std::uint64_t k = 0; k < 100; ++k) {
    writer.add_batch(card.batch(0, k));
    writer.add_batch(card.batch(3, k, k == 40 ? EDGESTAMP_SAMPLE_REGISTER_FILE : 0));
    if (k == 60) writer.add_batch(card.batch(3, 59));  // a repeated batch
  }
  // The card restarted: its sequence numbers from 0 again, a new run, not 20 repeated batches.
  for (std::uint64_t k = 0; k < 20; ++k) writer.add_batch(card.batch(3, k));
  writer.flush(true);
  const YAML::Node metadata = YAML::LoadFile(out + "/recording.yaml");
  ASSERT_EQ(metadata["axes"].size(), 1u);
  const YAML::Node axis = metadata["axes"][0];
  EXPECT_EQ(axis["id"].as<int>(), 3);
  EXPECT_EQ(axis["batches"].as<int>(), 99 + 20);
  EXPECT_EQ(axis["refused"].as<int>(), 1);
  EXPECT_EQ(axis["register_files"].as<int>(), 1);
  EXPECT_EQ(axis["repeated"].as<int>(), 1);
  EXPECT_EQ(axis["runs"].as<int>(), 2);
  EXPECT_EQ(axis["gaps"].as<int>(), 0) << "refused is not missing";
  ASSERT_EQ(axis["segments"].size(), 3u) << "a replay cannot run through the register file";
  EXPECT_EQ(axis["segments"][1]["scenario"].as<std::string>(), "axis3_from41");
  EXPECT_EQ(axis["segments"][2]["scenario"].as<std::string>(), "axis3_run2");
  EXPECT_FALSE(std::filesystem::exists(out + "/axis0"));
  const auto runs = replay(out + "/replay.yaml");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs.at("axis3").t_s.size(), 40u);
  EXPECT_EQ(runs.at("axis3_from41").t_s.size(), 59u);
  EXPECT_EQ(runs.at("axis3_run2").t_s.size(), 20u);
  EXPECT_FALSE(runs.at("axis3").has_reference) << "no truth was published";
}

// A full disk mid-recording (the events file made /dev/full): the flush fails naming the
// file, and what was on disk stays whole.
TEST(RecordingWriter, AWriteThatFailsNamesTheFileAndLeavesTheRowsBeforeItWhole) {
  const test::TempDir dir;
  const std::string out = (dir.path() / "rec").string();
  SyntheticCard card;
  RecordingWriter writer(options_for(out));
  for (std::uint64_t k = 0; k < 10; ++k) writer.add_batch(card.batch(0, k));
  writer.flush(false);
  const std::string before = slurp(out + "/axis0/events.csv");
  std::filesystem::rename(out + "/axis0/events.csv", out + "/axis0/kept.csv");
  std::filesystem::create_symlink("/dev/full", out + "/axis0/events.csv");
  for (std::uint64_t k = 10; k < 20; ++k) writer.add_batch(card.batch(0, k));
  test::expect_error([&] { writer.flush(false); },
                     {"axis0/events.csv: write failed: No space left on device"});
  EXPECT_EQ(slurp(out + "/axis0/kept.csv"), before);
  EXPECT_EQ(std::count(before.begin(), before.end(), '\n'), 1 + 9);
}

}  // namespace
}  // namespace edgestamp
