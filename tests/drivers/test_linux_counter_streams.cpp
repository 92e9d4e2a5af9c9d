// The Linux counter driver on recorded byte streams of struct counter_event, through a
// regular file and through a FIFO (the device path is the parameter): clean streams, short
// reads, garbage, a stream that stops, FIFO overflow, and the monotonic sample clock.
#include <gtest/gtest.h>
#include <time.h>

#include <cctype>
#include <chrono>
#include <random>

#include "linux_counter_support.hpp"

namespace edgestamp::test {
namespace {

constexpr std::uint64_t kPeriod = 1000000;  // ns at rate_hz 1000

enum class Kind { kFile, kFifo };

std::string name_of(const testing::TestParamInfo<Kind>& info) {
  return info.param == Kind::kFile ? "File" : "Fifo";
}

Params stream_params(const std::string& path) {
  Params params;
  params.set("device", path).set("counts_per_rev", "400").set("rate_hz", "1000");
  params.set("sample_clock", "stream");
  return params;
}

bool write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// The card on `bytes`, read until END: a file holds them before open; a FIFO gets them from
// a writer that opens after the card, writes them and closes.
std::vector<Reading> read_to_end(Kind kind, Params params, const std::string& bytes,
                                 std::string* statistics = nullptr, std::uint32_t capacity = 0) {
  TempDir dir;
  const std::string path = dir.file(kind == Kind::kFile ? "events.bin" : "events.fifo");
  if (kind == Kind::kFile) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    EXPECT_TRUE(fd >= 0 && write_all(fd, bytes));
    ::close(fd);
  } else {
    EXPECT_EQ(mkfifo(path.c_str(), 0600), 0);
  }
  params.set("device", path);
  const edgestamp_card_descriptor* driver = linux_counter_driver();
  edgestamp_card_properties properties{};
  char error[256] = "";
  EXPECT_EQ(driver->describe(params.data(), params.size(), 0, &properties, error, sizeof error), 0)
      << error;
  Card card(driver, params);
  EXPECT_NE(card.get(), nullptr) << card.error();
  if (card.get() == nullptr) return {};
  if (kind == Kind::kFifo) {
    const int writer = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
    EXPECT_GE(writer, 0);
    EXPECT_TRUE(write_all(writer, bytes));  // well under the pipe's 64 KiB
    ::close(writer);
  }
  std::vector<Reading> readings;
  for (int i = 0; i < 100000; ++i) {
    readings.push_back(read_sample(driver, card, capacity > 0 ? capacity : properties.fifo_depth));
    const int result = readings.back().result;
    if (result == EDGESTAMP_CARD_READ_END || result == EDGESTAMP_CARD_READ_ERROR) break;
  }
  if (statistics != nullptr) *statistics = card.statistics();
  return readings;
}

// The samples a correct driver gives: instants on the 1 ms grid from the first event's
// period, each with the events in (previous instant, instant].
struct Expected {
  std::uint64_t ticks;
  std::vector<edgestamp_card_event> events;
};

std::vector<Expected> expected_samples(const std::vector<edgestamp_card_event>& events) {
  std::vector<Expected> samples;
  if (events.empty()) return samples;
  std::uint64_t instant = events.front().ticks / kPeriod * kPeriod;
  std::size_t next = 0;
  while (next < events.size()) {
    Expected sample{instant, {}};
    while (next < events.size() && events[next].ticks <= instant) {
      sample.events.push_back(events[next++]);
    }
    samples.push_back(sample);
    instant += kPeriod;
  }
  return samples;
}

std::vector<edgestamp_card_event> ramp(std::size_t n, std::uint64_t t0, std::uint64_t count0) {
  std::vector<edgestamp_card_event> events;
  for (std::size_t i = 0; i < n; ++i) {
    // Uneven spacing, 2 to 5 events per sample.
    events.push_back({t0 + i * 290000 + (i % 3) * 17001, count0 + i});
  }
  return events;
}

std::string bytes_of(const std::vector<edgestamp_card_event>& events) {
  std::string bytes;
  for (const auto& e : events) bytes += bytes_of(Record{e.ticks, e.count});
  return bytes;
}

void expect_events_equal(const std::vector<edgestamp_card_event>& got,
                         const std::vector<edgestamp_card_event>& want, std::size_t sample) {
  ASSERT_EQ(got.size(), want.size()) << "sample " << sample;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].ticks, want[i].ticks) << "sample " << sample << " event " << i;
    EXPECT_EQ(got[i].count, want[i].count) << "sample " << sample << " event " << i;
  }
}

// The number in front of `what` ("... 200 records, ..."), the first such; ~0 if there is none.
// Plain parsing: std::regex trips g++ 12's -Wmaybe-uninitialized in the sanitizer build.
std::uint64_t stat(const std::string& statistics, const std::string& what) {
  for (std::size_t at = statistics.find(" " + what); at != std::string::npos;
       at = statistics.find(" " + what, at + 1)) {
    std::size_t begin = at;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(statistics[begin - 1])) != 0) {
      --begin;
    }
    if (begin < at) return std::stoull(statistics.substr(begin, at - begin));
  }
  return ~0ull;
}

class LinuxCounterStreams : public testing::TestWithParam<Kind> {};

TEST_P(LinuxCounterStreams, ACleanStreamIsDeliveredPerSampleByTimeStampExactly) {
  const auto events = ramp(200, 7000123456, 1000);
  const auto want = expected_samples(events);
  std::string statistics;
  const auto got = read_to_end(GetParam(), stream_params(""), bytes_of(events), &statistics);
  ASSERT_EQ(got.size(), want.size() + 1);
  std::uint64_t count = 0;
  for (std::size_t k = 0; k < want.size(); ++k) {
    ASSERT_EQ(got[k].result, EDGESTAMP_CARD_READ_SAMPLE) << got[k].error;
    EXPECT_EQ(got[k].sample.sample_ticks, want[k].ticks) << "sample " << k;
    expect_events_equal(got[k].events, want[k].events, k);
    if (!want[k].events.empty()) count = want[k].events.back().count;
    EXPECT_EQ(got[k].sample.sample_count, count);  // the last event's, initial_count before
    EXPECT_EQ(got[k].sample.overflow_count, 0u) << "sample " << k;
    EXPECT_EQ(got[k].sample.flags, 0u);
    EXPECT_EQ(got[k].sample.has_truth, 0u);
    EXPECT_FALSE(got[k].wrote_past_capacity);
  }
  // The recording's end ends the card, once its last event is delivered.
  EXPECT_EQ(got.back().result, EDGESTAMP_CARD_READ_END);
  EXPECT_EQ(stat(statistics, "records"), 200u) << statistics;
  EXPECT_EQ(stat(statistics, "events delivered"), 200u) << statistics;
  EXPECT_EQ(stat(statistics, "rejected"), 0u) << statistics;
  EXPECT_EQ(statistics.find('\n'), std::string::npos);
}

TEST_P(LinuxCounterStreams, ValuesAreMaskedToCounterBitsAndTheFirstSampleHasTheInitialCount) {
  // The first event is in the middle of its period: sample 0 (at the period's start) has no
  // event and reports initial_count.
  std::string bytes;
  const std::uint64_t values[] = {65534, 65535, 65536, 65537};
  for (int i = 0; i < 4; ++i) {
    bytes += bytes_of(Record{5000500000u + static_cast<std::uint64_t>(i) * 100000, values[i]});
  }
  Params params = stream_params("");
  params.set("counter_bits", "16").set("initial_count", "65533");
  const auto got = read_to_end(GetParam(), params, bytes);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].sample.sample_ticks, 5000000000u);
  EXPECT_TRUE(got[0].events.empty());
  EXPECT_EQ(got[0].sample.sample_count, 65533u);
  EXPECT_EQ(got[1].sample.sample_ticks, 5001000000u);
  ASSERT_EQ(got[1].events.size(), 4u);
  const std::uint64_t masked[] = {65534, 65535, 0, 1};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(got[1].events[static_cast<std::size_t>(i)].count, masked[i]);
  EXPECT_EQ(got[1].sample.sample_count, 1u);
  EXPECT_EQ(got[2].result, EDGESTAMP_CARD_READ_END);
}

TEST_P(LinuxCounterStreams, GarbageIsCountedFlaggedAsLostAndNeverDelivered) {
  const auto good = ramp(60, 9000000000, 0);
  std::mt19937 random(15);
  auto noise = [&](std::size_t n) {
    std::string bytes;
    for (std::size_t i = 0; i < n; ++i) bytes += static_cast<char>(random() & 0xff);
    return bytes;
  };
  // What precedes good event j, and how many losses it is worth.
  std::vector<std::uint32_t> lost_before(good.size(), 0);
  std::string bytes;
  for (std::size_t j = 0; j < good.size(); ++j) {
    if (j == 6) {  // another watch's record (count 1)
      Record foreign{good[j].ticks, 5};
      foreign.parent = 1;
      bytes += bytes_of(foreign);
      lost_before[j] = 1;
    } else if (j == 11) {  // the kernel could not read the count: status EIO
      Record failed{good[j].ticks, good[j].count};
      failed.status = EIO;
      bytes += bytes_of(failed);
      lost_before[j] = 1;
    } else if (j == 16) {  // a time stamp going back
      bytes += bytes_of(Record{good[j - 1].ticks - 5000, good[j].count});
      lost_before[j] = 1;
    } else if (j == 21) {  // 5 bytes inserted: at most one record's worth
      bytes += noise(5);
      lost_before[j] = 1;
    } else if (j == 31) {  // 37 bytes: could have hidden two records
      bytes += noise(37);
      lost_before[j] = 2;
    } else if (j == 41) {  // two index records of another channel
      for (int i = 0; i < 2; ++i) {
        Record index{good[j].ticks, 0};
        index.event = COUNTER_EVENT_INDEX;
        index.channel = 1;
        bytes += bytes_of(index);
      }
      lost_before[j] = 2;
    }
    bytes += bytes_of(Record{good[j].ticks, good[j].count});
  }
  bytes += noise(7);  // a record cut short by the end of the recording

  std::string statistics;
  const auto got = read_to_end(GetParam(), stream_params(""), bytes, &statistics);
  const auto want = expected_samples(good);
  ASSERT_GE(got.size(), want.size() + 1);
  std::size_t j = 0;
  std::uint64_t total_lost = 0;
  for (std::size_t k = 0; k < want.size(); ++k) {
    ASSERT_EQ(got[k].result, EDGESTAMP_CARD_READ_SAMPLE) << got[k].error;
    EXPECT_EQ(got[k].sample.sample_ticks, want[k].ticks);
    expect_events_equal(got[k].events, want[k].events, k);
    // A loss is reported with the first good event after it: the sample that shows the gap.
    std::uint32_t lost = 0;
    for (std::size_t i = 0; i < want[k].events.size(); ++i) lost += lost_before[j++];
    if (k + 1 == want.size()) lost += 1;  // the truncated tail, after the last event
    EXPECT_EQ(got[k].sample.overflow_count, lost) << "sample " << k;
    total_lost += got[k].sample.overflow_count;
  }
  EXPECT_EQ(total_lost, 9u);
  EXPECT_EQ(got.back().result, EDGESTAMP_CARD_READ_END);
  EXPECT_EQ(stat(statistics, "events delivered"), 60u) << statistics;
  EXPECT_EQ(stat(statistics, "rejected"), 5u) << statistics;
  EXPECT_NE(statistics.find("foreign watch 3, status 1, backwards 1"), std::string::npos)
      << statistics;
  EXPECT_EQ(stat(statistics, "garbage bytes"), 5u + 37u + 7u) << statistics;
  EXPECT_EQ(stat(statistics, "spans"), 3u) << statistics;
}

TEST_P(LinuxCounterStreams, RandomBytesNeverCrashAndEveryByteIsAccountedFor) {
  std::mt19937 random(1515);
  std::string bytes;
  for (int i = 0; i < 40000; ++i) bytes += static_cast<char>(random() & 0xff);
  std::string statistics;
  Params params = stream_params("");
  params.set("watch", "off");
  const auto got = read_to_end(GetParam(), params, bytes, &statistics);
  // Without a single record of its watch there is no stream clock, so no sample; the end of
  // the bytes ends the card.
  ASSERT_FALSE(got.empty());
  for (std::size_t i = 0; i + 1 < got.size(); ++i) {
    EXPECT_EQ(got[i].result, EDGESTAMP_CARD_READ_NO_SAMPLE);
  }
  EXPECT_EQ(got.back().result, EDGESTAMP_CARD_READ_END);
  EXPECT_EQ(stat(statistics, "events delivered"), 0u) << statistics;
  EXPECT_EQ(stat(statistics, "garbage bytes"), 40000u) << statistics;
}

TEST_P(LinuxCounterStreams, MoreEventsInASampleThanTheFifoKeepTheNewestAndCountTheOldest) {
  std::vector<edgestamp_card_event> events;
  for (std::uint64_t i = 0; i < 10; ++i) events.push_back({4000000000u + i * 50000, 100 + i});
  for (std::uint64_t i = 0; i < 2; ++i) events.push_back({4001200000u + i * 50000, 110 + i});
  Params params = stream_params("");
  params.set("fifo_depth", "4");
  auto got = read_to_end(GetParam(), params, bytes_of(events));
  ASSERT_EQ(got.size(), 4u);  // samples at 4.000 s (1 event), 4.001 s (9), 4.002 s (2), END
  expect_events_equal(got[0].events, {events[0]}, 0);
  expect_events_equal(got[1].events, {events[6], events[7], events[8], events[9]}, 1);
  EXPECT_EQ(got[1].sample.overflow_count, 5u);
  EXPECT_EQ(got[1].sample.sample_count, 109u);
  expect_events_equal(got[2].events, {events[10], events[11]}, 2);
  EXPECT_EQ(got[2].sample.overflow_count, 0u);

  // A host that gives less room than fifo_depth gets the newest that fit, never more.
  got = read_to_end(GetParam(), params, bytes_of(events), nullptr, 3);
  ASSERT_EQ(got.size(), 4u);
  expect_events_equal(got[1].events, {events[7], events[8], events[9]}, 1);
  EXPECT_EQ(got[1].sample.overflow_count, 6u);
  for (const auto& reading : got) EXPECT_FALSE(reading.wrote_past_capacity);
}

TEST_P(LinuxCounterStreams, InferLostCountsTheEventsACountJumpSkippedOnlyWhenAsked) {
  // One event per sample. 3 -> 10 skipped 6 counts; 10 -> 12 skipped one, already counted as
  // the record the kernel failed to read; 11 -> 9 skipped one going down.
  const std::uint64_t values[] = {1, 2, 3, 10, 12, 11, 9};
  std::string bytes;
  for (std::uint64_t i = 0; i < 7; ++i) {
    if (i == 4) {
      Record failed{6000000000u + i * kPeriod - 1, 11};
      failed.status = EIO;
      bytes += bytes_of(failed);
    }
    bytes += bytes_of(Record{6000000000u + i * kPeriod, values[i]});
  }
  for (const bool infer : {true, false}) {
    SCOPED_TRACE(infer ? "infer_lost on" : "infer_lost off");
    Params params = stream_params("");
    params.set("infer_lost", infer ? "on" : "off");
    std::string statistics;
    const auto got = read_to_end(GetParam(), params, bytes, &statistics);
    ASSERT_EQ(got.size(), 8u);
    const std::uint32_t lost_on[] = {0, 0, 0, 6, 1, 0, 1};
    const std::uint32_t lost_off[] = {0, 0, 0, 0, 1, 0, 0};
    for (std::size_t k = 0; k < 7; ++k) {
      ASSERT_EQ(got[k].events.size(), 1u);
      EXPECT_EQ(got[k].events[0].count, values[k]);
      EXPECT_EQ(got[k].sample.overflow_count, infer ? lost_on[k] : lost_off[k]) << "sample " << k;
    }
    EXPECT_EQ(stat(statistics, "inferred lost"), infer ? 7u : 0u) << statistics;
  }

  // Through a wrap of a 16-bit counter, one count per event loses nothing.
  bytes.clear();
  const std::uint64_t wrapping[] = {65534, 65535, 65536, 65537, 65536, 65535};
  for (std::uint64_t i = 0; i < 6; ++i)
    bytes += bytes_of(Record{6000000000u + i * 1000, wrapping[i]});
  Params params = stream_params("");
  params.set("infer_lost", "on").set("counter_bits", "16");
  const auto got = read_to_end(GetParam(), params, bytes);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].events.size() + got[1].events.size(), 6u);
  EXPECT_EQ(got[0].sample.overflow_count + got[1].sample.overflow_count, 0u);
}

INSTANTIATE_TEST_SUITE_P(Sources, LinuxCounterStreams, testing::Values(Kind::kFile, Kind::kFifo),
                         name_of);

}  // namespace
}  // namespace edgestamp::test
