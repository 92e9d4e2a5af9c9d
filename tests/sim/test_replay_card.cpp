#include "edgestamp/sim/replay_card.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "edgestamp/core/csv_reader.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::TempDir;

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

std::string error_of(const ReplaySettings& settings) {
  try {
    ReplayCard card(settings);
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    return message;
  }
  ADD_FAILURE() << "expected edgestamp::Error";
  return {};
}

// 1 kHz clock, 100 Hz controller: 10 ticks per sample.
ReplaySettings settings_for(const std::string& events_path) {
  ReplaySettings s;
  s.events_path = events_path;
  s.clock_hz = 1000.0;
  s.rate_hz = 100.0;
  s.counts_per_rev = 400.0;
  return s;
}

std::vector<RawBatch> replay_all(CounterCard& card) {
  std::vector<RawBatch> batches;
  RawBatch batch;
  while (card.next(batch)) batches.push_back(batch);
  EXPECT_FALSE(card.next(batch)) << "an exhausted card must stay exhausted";
  return batches;
}

std::vector<RawBatch> replay(const ReplaySettings& settings) {
  ReplayCard card(settings);
  return replay_all(card);
}

using Pairs = std::vector<std::pair<std::uint64_t, std::uint64_t>>;
Pairs pairs(const std::vector<RawEvent>& events) {
  Pairs out;
  for (const RawEvent& e : events) out.emplace_back(e.ticks, e.count);
  return out;
}

constexpr char kFourSamples[] =
    "ticks,count\n95,5\n100,6\n103,7\n107,8\n110,9\n121,8\n125,7\n128,6\n129,5\n130,4\n";

TEST(ReplayCard, HandBuiltLogGivesExactBatches) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", kFourSamples));
  s.first_sample_ticks = 100;
  s.initial_count = 4;
  s.initial_position_rad = 0.25;
  ReplayCard card(s);
  EXPECT_EQ(card.sample_count(), 4u);
  const std::vector<RawBatch> b = replay_all(card);
  ASSERT_EQ(b.size(), 4u);
  // 95 precedes the first sample and 100 is on it: both belong to sample 0.
  EXPECT_EQ(pairs(b[0].events), (Pairs{{95, 5}, {100, 6}}));
  EXPECT_EQ(pairs(b[1].events), (Pairs{{103, 7}, {107, 8}, {110, 9}}));
  EXPECT_TRUE(b[2].events.empty());
  EXPECT_EQ(pairs(b[3].events), (Pairs{{121, 8}, {125, 7}, {128, 6}, {129, 5}, {130, 4}}));
  const std::uint64_t counts[] = {6, 9, 9, 4};
  for (std::uint64_t k = 0; k < 4; ++k) {
    EXPECT_EQ(b[k].sequence, k);
    EXPECT_DOUBLE_EQ(b[k].t_s, static_cast<double>(k) / 100.0);
    EXPECT_EQ(b[k].sample_ticks_raw, 100 + 10 * k);
    EXPECT_EQ(b[k].sample_count_raw, counts[k]);
    EXPECT_EQ(b[k].overflow_count, 0u);
    EXPECT_FALSE(b[k].truth.has_value());
  }
  const CardProperties& p = card.properties();
  EXPECT_EQ(p.clock_hz, 1000.0);
  EXPECT_EQ(p.rate_hz, 100.0);
  EXPECT_EQ(p.counts_per_rev, 400.0);
  EXPECT_EQ(p.widths.counter_bits, 32u);
  // Sample 0 reads count 6, two counts past initial_count 4.
  EXPECT_DOUBLE_EQ(p.initial_position_rad, 0.25 + 2.0 * 2.0 * std::numbers::pi / 400.0);
}

TEST(ReplayCard, SixteenBitWrapsOfTicksAndCountDecodeToTheTruth) {
  struct TrueEvent {
    std::int64_t ticks, count;
  };
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> short_gap(0, 1500), long_gap(20000, 32000);
  std::bernoulli_distribution rare(0.01), up(0.8);
  std::vector<TrueEvent> truth;
  std::int64_t ticks = 64990, count = -3;  // first event just before the first sample
  std::string csv = "ticks,count\n";
  for (int i = 0; i < 120000; ++i) {
    count += up(rng) ? 1 : -1;
    truth.push_back({ticks, count});
    csv += std::to_string(ticks & 0xffff) + "," + std::to_string(count & 0xffff) + "\n";
    ticks += rare(rng) ? long_gap(rng) : short_gap(rng);
  }
  ASSERT_GT(truth.back().count, 65536 + 1000) << "the counter must wrap fully";

  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", csv));
  s.clock_hz = 1e6;
  s.rate_hz = 1e3;
  s.counter_bits = s.timestamp_bits = 16;
  s.first_sample_ticks = 65000;
  s.initial_count = static_cast<std::uint64_t>(-3 & 0xffff);
  ReplayCard card(s);
  const std::int64_t last_offset = truth.back().ticks - 65000;
  EXPECT_EQ(card.sample_count(), static_cast<std::uint64_t>((last_offset + 999) / 1000 + 1));

  RegisterDecoder decoder(card.properties().widths);
  std::vector<Event> out(64);
  std::size_t next_truth = 0;
  std::int64_t expected_count = -3;
  RawBatch batch;
  while (card.next(batch)) {
    const Sample sample =
        decoder.decode(batch.sample_ticks_raw, batch.sample_count_raw, batch.events.data(),
                       batch.events.size(), out.data(), out.size(), batch.overflow_count);
    const auto k = static_cast<std::int64_t>(batch.sequence);
    ASSERT_EQ(sample.sample_ticks, 65000 + 1000 * k);
    ASSERT_EQ(sample.overflow_count, 0u);
    for (std::uint32_t i = 0; i < sample.event_count; ++i, ++next_truth) {
      ASSERT_LT(next_truth, truth.size());
      ASSERT_EQ(sample.events[i].ticks, truth[next_truth].ticks) << "event " << next_truth;
      ASSERT_EQ(sample.events[i].count, truth[next_truth].count) << "event " << next_truth;
      ASSERT_LE(sample.events[i].ticks, sample.sample_ticks);
      if (k > 0) {
        ASSERT_GT(sample.events[i].ticks, sample.sample_ticks - 1000);
      }
      expected_count = truth[next_truth].count;
    }
    ASSERT_EQ(sample.sample_count, expected_count) << "sample " << k;
  }
  EXPECT_EQ(next_truth, truth.size());
}

TEST(ReplayCard, SamplesZeroStopsWithTheSampleOfTheLastEvent) {
  TempDir dir;
  const std::vector<RawBatch> b =
      replay(settings_for(dir.write("events.csv", "ticks,count\n3,1\n14,2\n25,3\n")));
  ASSERT_EQ(b.size(), 4u);  // 25 is delivered with the sample at 30
  EXPECT_EQ(pairs(b[3].events), (Pairs{{25, 3}}));
}

TEST(ReplayCard, ExplicitSamplesCutTheLogOrHoldTheCounterAfterIt) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n3,1\n14,2\n25,3\n"));
  s.samples = 2;
  const std::vector<RawBatch> cut = replay(s);
  ASSERT_EQ(cut.size(), 2u);  // 14 and 25 are never delivered
  EXPECT_TRUE(cut[0].events.empty());
  EXPECT_EQ(cut[0].sample_count_raw, 0u);
  EXPECT_EQ(pairs(cut[1].events), (Pairs{{3, 1}}));
  EXPECT_EQ(cut[1].sample_count_raw, 1u);
  s.samples = 6;
  const std::vector<RawBatch> held = replay(s);
  ASSERT_EQ(held.size(), 6u);
  for (std::size_t k = 4; k < 6; ++k) {
    EXPECT_TRUE(held[k].events.empty());
    EXPECT_EQ(held[k].sample_count_raw, 3u);
    EXPECT_EQ(held[k].sample_ticks_raw, 10 * k);
  }
}

TEST(ReplayCard, FifoDepthKeepsTheNewestAndCountsTheDropped) {
  TempDir dir;
  ReplaySettings s = settings_for(
      dir.write("events.csv", "ticks,count\n0,1\n6,2\n7,3\n8,4\n9,5\n10,6\n16,7\n17,8\n"));
  s.fifo_depth = 2;
  const std::vector<RawBatch> b = replay(s);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(pairs(b[0].events), (Pairs{{0, 1}}));
  EXPECT_EQ(b[0].overflow_count, 0u);
  EXPECT_EQ(pairs(b[1].events), (Pairs{{9, 5}, {10, 6}}));
  EXPECT_EQ(b[1].overflow_count, 3u);
  EXPECT_EQ(b[1].sample_count_raw, 6u);
  EXPECT_EQ(pairs(b[2].events), (Pairs{{16, 7}, {17, 8}}));
  EXPECT_EQ(b[2].overflow_count, 0u);
}

TEST(ReplayCard, TruthRowsAreAttachedBySampleNumber) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n3,1\n14,2\n"));
  // t only has to name its sample (jitter below half a period); a spare last row is allowed.
  s.truth_path = dir.write("truth.csv",
                           "t,position,velocity,acceleration\r\n0,0.5,1,-2\r\n0.0104,0.75,1.5,"
                           "-2.5\r\n0.02,1,2,-3\r\n0.03,9,9,9\r\n");
  const std::vector<RawBatch> b = replay(s);
  ASSERT_EQ(b.size(), 3u);
  const double expected[3][3] = {{0.5, 1, -2}, {0.75, 1.5, -2.5}, {1, 2, -3}};
  for (std::size_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(b[k].truth.has_value());
    EXPECT_EQ(b[k].truth->position_rad, expected[k][0]);
    EXPECT_EQ(b[k].truth->velocity_rad_s, expected[k][1]);
    EXPECT_EQ(b[k].truth->acceleration_rad_s2, expected[k][2]);
  }
}

TEST(ReplayCard, AcceptsCrLfAndACompleteLastLineWithoutNewline) {
  TempDir dir;
  const std::vector<RawBatch> b =
      replay(settings_for(dir.write("events.csv", "ticks,count\r\n3,1\r\n14,2")));
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(pairs(b[2].events), (Pairs{{14, 2}}));
}

// One malformed file per test: the message must name the file and the offending line.
struct Malformed {
  const char* name;
  const char* text;     // nullptr: no file at all
  const char* message;  // what follows the file's path
  unsigned bits = 16;   // both register widths
};

// gtest would otherwise print the raw bytes of the struct when a case fails.
void PrintTo(const Malformed& c, std::ostream* out) { *out << c.name; }

std::string case_name(const ::testing::TestParamInfo<Malformed>& info) { return info.param.name; }

class MalformedEventLog : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedEventLog, IsRefusedNamingFileAndLine) {
  TempDir dir;
  const char* text = GetParam().text;
  ReplaySettings s = settings_for(text ? dir.write("events.csv", text) : dir.write("x", "") + "y");
  s.counter_bits = s.timestamp_bits = GetParam().bits;
  EXPECT_TRUE(Contains(error_of(s), s.events_path + GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    ReplayCard, MalformedEventLog,
    ::testing::Values(
        Malformed{"BadHeader", "tick,count\n1,2\n",
                  ":1: header is 'tick,count', expected 'ticks,count'"},
        Malformed{"NonNumericField", "ticks,count\n1,2\n5,abc\n",
                  ":3: field 2 'abc' is not an unsigned integer"},
        Malformed{"NegativeNumber", "ticks,count\n1,2\n-5,3\n",
                  ":3: field 1 '-5' is not an unsigned integer"},
        Malformed{"LeadingSpace", "ticks,count\n1,2\n 5,3\n",
                  ":3: field 1 ' 5' is not an unsigned integer"},
        Malformed{"TooManyFields", "ticks,count\n1,2\n5,3\n7,3,1\n", ":4: 3 fields, expected 2"},
        Malformed{"TooFewFields", "ticks,count\n1,2\n5\n", ":3: 1 field, expected 2"},
        Malformed{"ValueBeyondWidth", "ticks,count\n1,2\n5,70000\n",
                  ":3: field 'count' = 70000 does not fit in 16 bits"},
        Malformed{"BlankLine", "ticks,count\n1,2\n\n5,3\n", ":3: blank line"},
        Malformed{"BlankLastCrLfLine", "ticks,count\r\n1,2\r\n5,3\r\n\r\n", ":4: blank line"},
        Malformed{"TruncatedLastLine", "ticks,count\n1,2\n5,3\n7",
                  ":4: last line is truncated (no newline and fewer fields)"},
        Malformed{"TruncatedLastField", "ticks,count\n1,2\n5,3\n7,",
                  ":4: last line is truncated (no newline, last field empty)"},
        Malformed{"EmptyFile", "", ": file is empty"},
        Malformed{"MissingFile", nullptr, ": cannot open: No such file or directory"},
        Malformed{"BeyondSixtyFourBits", "ticks,count\n18446744073709551616,1\n",
                  ":2: field 'ticks' = 18446744073709551616 does not fit in 64 bits", 64},
        Malformed{"TicksGoBackwards", "ticks,count\n100,1\n110,2\n105,3\n",
                  ":4: ticks go backwards or jump by more than half the register range (110 to "
                  "105)"},
        Malformed{"TicksJumpOverHalfTheRange", "ticks,count\n100,1\n40000,2\n",
                  ":3: ticks go backwards or jump by more than half the register range (100 to "
                  "40000)"}),
    case_name);

class MalformedTruth : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedTruth, IsRefusedNamingFileAndLine) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n3,1\n14,2\n"));
  s.truth_path = dir.write("truth.csv", GetParam().text);
  EXPECT_TRUE(Contains(error_of(s), s.truth_path + GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    ReplayCard, MalformedTruth,
    ::testing::Values(
        Malformed{"WrongHeader", "t,pos,vel,acc\n0,0,0,0\n",
                  ":1: header is 't,pos,vel,acc', expected 't,position,velocity,acceleration'"},
        Malformed{"TimeMismatch",
                  "t,position,velocity,acceleration\n0,0,0,0\n0.01,0,0,0\n0.027,0,0,0\n",
                  ":4: t = 0.027 s, expected 0.02 s (sample 2) within half a sample period"},
        Malformed{"NotFinite", "t,position,velocity,acceleration\n0,0,0,0\n0.01,nan,0,0\n",
                  ":3: field 2 'nan' is not a finite number"},
        Malformed{"TooFewRows", "t,position,velocity,acceleration\n0,0,0,0\n0.01,0,0,0\n",
                  ": 2 rows, but 3 samples are replayed"}),
    case_name);

TEST(ReplayCard, BadSettingsNameTheKey) {
  TempDir dir;
  const ReplaySettings good = settings_for(dir.write("events.csv", "ticks,count\n3,1\n"));
  const std::vector<std::pair<std::function<void(ReplaySettings&)>, std::string>> cases = {
      {[](ReplaySettings& s) { s.clock_hz = 0; }, "card.clock_hz = 0: must be finite and > 0"},
      {[](ReplaySettings& s) { s.rate_hz = std::nan(""); }, "card.rate_hz = nan"},
      {[](ReplaySettings& s) { s.counts_per_rev = -400; }, "card.counts_per_rev = -400"},
      {[](ReplaySettings& s) { s.counter_bits = 24; }, "counter_bits = 24: must be 16, 32 or 64"},
      {[](ReplaySettings& s) {
         s.clock_hz = 1e7;
         s.timestamp_bits = 16;
       },
       "100000 ticks per sample: must be less than one wrap of the 16-bit"},
      {[](ReplaySettings& s) {
         s.timestamp_bits = 16;
         s.first_sample_ticks = 70000;
       },
       "card.first_sample_ticks = 70000 does not fit in 16 bits"},
      {[](ReplaySettings& s) { s.events_path.clear(); }, "card.events: no event log path"},
  };
  for (const auto& [change, message] : cases) {
    ReplaySettings s = good;
    change(s);
    EXPECT_TRUE(Contains(error_of(s), message));
  }
}

TEST(ReplayCard, ClockToRateRatioMustBeWhole) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n3,1\n"));
  s.rate_hz = 300.0;
  EXPECT_TRUE(Contains(error_of(s),
                       "card.clock_hz / card.rate_hz = 3.3333333333333335: must be "
                       "a whole number (at least 1) of clock ticks"));
  s.rate_hz = 100.0;
  s.clock_hz = 1000.0 * (1.0 + 1e-12);  // 10 ticks, as floating point may compute it
  ReplayCard card(s);
  RawBatch batch;
  ASSERT_TRUE(card.next(batch) && card.next(batch));
  EXPECT_EQ(batch.sample_ticks_raw, 10u);
}

TEST(ReplayCard, EmptyLogNeedsAnExplicitSampleCount) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n"));
  EXPECT_TRUE(Contains(error_of(s), s.events_path + ": no events"));
  s.samples = 3;
  s.initial_count = 42;
  const std::vector<RawBatch> b = replay(s);
  ASSERT_EQ(b.size(), 3u);
  for (const RawBatch& batch : b) EXPECT_EQ(batch.sample_count_raw, 42u);
}

// Issue 14, resource limits: a file that is not a regular file is refused before any read
// (a FIFO without a writer used to block the open forever, /dev/zero to fill the memory), and
// the result comes at once.
TEST(ReplayCard, AFifoOrADeviceAsEventLogIsRefusedBeforeAnyRead) {
  TempDir dir;
  const std::string fifo = (dir.path() / "events.csv").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(Contains(error_of(settings_for(fifo)),
                       fifo + ": is a FIFO, not a regular file: give a CSV file"));
  EXPECT_TRUE(Contains(error_of(settings_for("/dev/zero")),
                       "/dev/zero: is a character device, not a regular file"));
  ReplaySettings truth = settings_for(dir.write("log.csv", "ticks,count\n3,1\n"));
  truth.truth_path = fifo;
  EXPECT_TRUE(Contains(error_of(truth), fifo + ": is a FIFO"));
}

// The largest amount of memory this process has held (VmHWM), in bytes.
std::uint64_t peak_rss_bytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

// A 2 GB sparse file took 4.2 GB of memory before its bad header was reported: the first
// line was read whole. Now the header is checked from the first bytes, and a line is at most
// kMaxCsvLineBytes, also after a good header.
TEST(ReplayCard, ASparseTwoGigabyteLogIsRefusedFromItsFirstBytesInBoundedMemory) {
  TempDir dir;
  const std::uint64_t before = peak_rss_bytes();
  const std::string path = dir.write("events.csv", "");
  ASSERT_EQ(::truncate(path.c_str(), off_t{2} << 30), 0);
  EXPECT_TRUE(Contains(error_of(settings_for(path)),
                       path + ":1: header is '\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00"));
  const std::string after_header = dir.write("events2.csv", "ticks,count\n3,1\n");
  ASSERT_EQ(::truncate(after_header.c_str(), off_t{2} << 30), 0);
  EXPECT_TRUE(Contains(error_of(settings_for(after_header)),
                       after_header + ":3: line is longer than 4096 bytes"));
  EXPECT_LT(peak_rss_bytes() - before, std::uint64_t{64} << 20);
}

TEST(ReplayCard, ALineLongerThanTheLimitIsRefusedNamingIt) {
  TempDir dir;
  const std::string long_field(kMaxCsvLineBytes + 1, '7');
  ReplaySettings s =
      settings_for(dir.write("events.csv", "ticks,count\n3,1\n" + long_field + "\n"));
  EXPECT_TRUE(Contains(error_of(s), s.events_path + ":3: line is longer than 4096 bytes: not a "
                                                    "line of this file ('777"));
  // The limit is on the line itself: a longest line ending in \r\n is still read (and then
  // refused for its content, not its length).
  const std::string longest = "1," + std::string(kMaxCsvLineBytes - 2, '1');
  s = settings_for(dir.write("events2.csv", "ticks,count\n" + longest + "\r\n"));
  EXPECT_TRUE(Contains(error_of(s), ":2: field 'count' = 111"));
}

TEST(ReplayCard, MoreRowsThanTheLimitAreRefusedAtTheFirstRowBeyond) {
  TempDir dir;
  ReplaySettings s = settings_for(dir.write("events.csv", "ticks,count\n3,1\n4,2\n5,3\n6,4\n"));
  s.max_rows = 3;
  EXPECT_TRUE(Contains(error_of(s),
                       s.events_path + ":5: more than 3 rows: a replay reads at most that many"));
  s.max_rows = 4;
  s.truth_path = dir.write("truth.csv",
                           "t,position,velocity,acceleration\n0,0,0,0\n0.01,0,0,0\n"
                           "0.02,0,0,0\n0.03,0,0,0\n0.04,0,0,0\n");
  EXPECT_TRUE(Contains(error_of(s), s.truth_path + ":6: more than 4 rows"));
  EXPECT_EQ(kMaxReplayRows, std::uint64_t{1} << 25);
}

}  // namespace
}  // namespace edgestamp
