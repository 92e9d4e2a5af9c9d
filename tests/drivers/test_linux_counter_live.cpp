// The Linux counter driver reading while the stream is being written: a FIFO fed between
// reads (records split at odd byte boundaries, a writer that pauses, stops, or has not
// opened yet), the monotonic sample clock, and an endless source of garbage.
#include <gtest/gtest.h>
#include <time.h>

#include <chrono>

#include "allocation_counter.hpp"
#include "linux_counter_support.hpp"

namespace edgestamp::test {
namespace {

constexpr std::uint64_t kPeriod = 1000000;  // ns at rate_hz 1000

std::uint64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000000u +
         static_cast<std::uint64_t>(now.tv_nsec);
}

// A FIFO with the card reading it and the test writing it, in one thread: each write lands
// before the next read, so what a read sees is exact.
class LiveFifo {
 public:
  explicit LiveFifo(Params params) {
    path_ = dir_.file("counter.fifo");
    EXPECT_EQ(mkfifo(path_.c_str(), 0600), 0);
    params.set("device", path_);
    card_ = std::make_unique<Card>(linux_counter_driver(), params);
    EXPECT_NE(card_->get(), nullptr) << card_->error();
  }
  ~LiveFifo() { close_writer(); }
  void open_writer() { writer_ = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK); }
  int writer() {
    if (writer_ < 0) open_writer();
    return writer_;
  }
  void write(const std::string& bytes) {
    if (writer_ < 0) open_writer();
    ASSERT_EQ(::write(writer_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void close_writer() {
    if (writer_ >= 0) ::close(writer_);
    writer_ = -1;
  }
  Reading read(std::uint32_t capacity = 256) {
    return read_sample(linux_counter_driver(), *card_, capacity);
  }
  const Card& card() const { return *card_; }

 private:
  TempDir dir_;
  std::string path_;
  std::unique_ptr<Card> card_;
  int writer_ = -1;
};

Params live_params(const std::string& clock) {
  Params params;
  params.set("device", "").set("counts_per_rev", "400").set("rate_hz", "1000");
  params.set("sample_clock", clock);
  return params;
}

TEST(LinuxCounterLive, RecordsSplitAtOddByteBoundariesAcrossReadsAreReassembledExactly) {
  LiveFifo fifo(live_params("stream"));
  // About 3 events per sample from t = 2 s; record i is at bytes [24 i, 24 i + 24).
  std::string bytes;
  std::vector<edgestamp_card_event> events;
  for (std::uint64_t i = 0; i < 90; ++i) {
    events.push_back({2000000000u + i * 333333 + 1, 500 + i});
    bytes += bytes_of(Record{events.back().ticks, events.back().count});
  }
  auto up_to = [&](std::uint64_t instant) {  // how many events a sample at `instant` has seen
    std::size_t n = 0;
    while (n < events.size() && events[n].ticks <= instant) ++n;
    return n;
  };
  // Before the first whole record there is no stream clock yet: no sample, not the end.
  fifo.write(bytes.substr(0, 10));
  EXPECT_EQ(fifo.read().result, EDGESTAMP_CARD_READ_NO_SAMPLE);
  std::size_t written = 10;
  std::size_t delivered = 0;
  // Sample k is at 2 s + k ms. Before each read the writer has written its events, the next
  // record and an odd number of bytes of the ones after: every read ends inside a record.
  for (std::size_t k = 0; k < 31; ++k) {
    const std::uint64_t instant = 2000000000u + k * kPeriod;
    const std::size_t cut =
        std::min(bytes.size(), std::max(written, (up_to(instant) + 1) * 24 + 1 + (k * 7) % 40));
    if (cut > written) fifo.write(bytes.substr(written, cut - written));
    written = cut;
    const Reading r = fifo.read();
    ASSERT_EQ(r.result, EDGESTAMP_CARD_READ_SAMPLE) << "sample " << k << ": " << r.error;
    EXPECT_EQ(r.sample.sample_ticks, instant);
    ASSERT_EQ(r.events.size(), up_to(instant) - delivered) << "sample " << k;
    for (std::size_t i = 0; i < r.events.size(); ++i) {
      EXPECT_EQ(r.events[i].ticks, events[delivered + i].ticks);
      EXPECT_EQ(r.events[i].count, events[delivered + i].count);
    }
    delivered += r.events.size();
    EXPECT_EQ(r.sample.overflow_count, 0u) << "sample " << k;
  }
  EXPECT_EQ(delivered, events.size());
  // The writer closes: the FIFO's end ends the card.
  fifo.close_writer();
  EXPECT_EQ(fifo.read().result, EDGESTAMP_CARD_READ_END);
  const std::string statistics = fifo.card().statistics();
  EXPECT_NE(statistics.find(" 0 rejected"), std::string::npos) << statistics;
  EXPECT_EQ(statistics.find(" 0 short reads"), std::string::npos) << statistics;
}

TEST(LinuxCounterLive, AStreamThatStopsIsAStandstillUntilItsWriterCloses) {
  LiveFifo fifo(live_params("stream"));
  std::string bytes;
  for (std::uint64_t i = 0; i < 6; ++i) bytes += bytes_of(Record{3000000000u + i * 400000, i + 1});
  fifo.write(bytes);
  std::size_t delivered = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const Reading r = fifo.read();
    ASSERT_EQ(r.result, EDGESTAMP_CARD_READ_SAMPLE) << r.error;
    EXPECT_EQ(r.sample.sample_ticks, 3000000000u + k * kPeriod);
    EXPECT_EQ(r.sample.overflow_count, 0u);
    delivered += r.events.size();
    // Nothing moves after the last event: the counter holds its count, samples go on empty.
    if (k >= 3) {
      EXPECT_TRUE(r.events.empty());
      EXPECT_EQ(r.sample.sample_count, 6u);
    }
  }
  EXPECT_EQ(delivered, 6u);
  // The writer comes back after the pause: its events are delivered in order.
  fifo.write(bytes_of(Record{3049500000u, 7}));
  const Reading resumed = fifo.read();
  ASSERT_EQ(resumed.events.size(), 1u);
  EXPECT_EQ(resumed.events[0].count, 7u);
  fifo.close_writer();
  EXPECT_EQ(fifo.read().result, EDGESTAMP_CARD_READ_END);
}

TEST(LinuxCounterLive, AFifoWhoseWriterHasNotOpenedYetIsNotTheEnd) {
  LiveFifo stream(live_params("stream"));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(stream.read().result, EDGESTAMP_CARD_READ_NO_SAMPLE);
  stream.write(bytes_of(Record{1000000000u, 1}));
  const Reading first = stream.read();
  ASSERT_EQ(first.result, EDGESTAMP_CARD_READ_SAMPLE) << first.error;
  EXPECT_EQ(first.events.size(), 1u);

  // With the monotonic clock the samples run from the start, empty.
  LiveFifo monotonic(live_params("monotonic"));
  for (int i = 0; i < 3; ++i) {
    const Reading r = monotonic.read();
    EXPECT_EQ(r.result, EDGESTAMP_CARD_READ_SAMPLE) << r.error;
    EXPECT_TRUE(r.events.empty());
    EXPECT_EQ(r.sample.overflow_count, 0u);
  }
}

TEST(LinuxCounterLive, TheMonotonicClockSamplesNowAndHoldsEventsStampedLater) {
  LiveFifo fifo(live_params("monotonic"));
  const std::uint64_t now = monotonic_ns();
  fifo.write(bytes_of(Record{now - 2000000, 41}) + bytes_of(Record{now - 1000000, 42}) +
             bytes_of(Record{now + 60000000000u, 43}));
  const std::uint64_t before = monotonic_ns();
  const Reading r = fifo.read();
  const std::uint64_t after = monotonic_ns();
  ASSERT_EQ(r.result, EDGESTAMP_CARD_READ_SAMPLE) << r.error;
  // The sample instant is CLOCK_MONOTONIC at read(), the clock the kernel stamps events with.
  EXPECT_GE(r.sample.sample_ticks, before);
  EXPECT_LE(r.sample.sample_ticks, after);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[1].count, 42u);
  EXPECT_EQ(r.sample.sample_count, 42u);
  // An event a minute ahead of now waits; instants keep increasing.
  const Reading next = fifo.read();
  EXPECT_TRUE(next.events.empty());
  EXPECT_GT(next.sample.sample_ticks, r.sample.sample_ticks);
}

TEST(LinuxCounterLive, AnEndlessSourceIsReadInBoundedWorkPerSampleAndFlagged) {
  // /dev/zero as a "recorded stream": never ends, never a record of the watch.
  Params params = live_params("monotonic");
  params.set("device", "/dev/zero").set("watch", "off").set("fifo_depth", "16");
  Card card(linux_counter_driver(), params);
  ASSERT_NE(card.get(), nullptr) << card.error();
  for (int i = 0; i < 5; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const Reading r = read_sample(linux_counter_driver(), card, 16);
    const auto took = std::chrono::steady_clock::now() - start;
    ASSERT_EQ(r.result, EDGESTAMP_CARD_READ_SAMPLE) << r.error;
    EXPECT_TRUE(r.events.empty());
    // 4 x fifo_depth + 64 records per read: 128 zero records, each a lost record.
    EXPECT_EQ(r.sample.overflow_count, 128u);
    EXPECT_LT(took, std::chrono::milliseconds(50));
  }
}

TEST(LinuxCounterLive, ReadNeverAllocatesWhateverTheStreamBrings) {
  if (!allocation_counting()) GTEST_SKIP() << "allocations are not counted under a sanitizer";
  Params params = live_params("stream");
  params.set("fifo_depth", "8").set("infer_lost", "on");
  LiveFifo fifo(params);
  // Everything a read can meet: split records, bursts over fifo_depth, value jumps, rejected
  // records and garbage; built before counting.
  std::string bytes;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const std::uint64_t t = 8000000000u + i * 100000;  // 10 events per sample: over the FIFO
    if (i % 97 == 5) bytes += "garbage";
    if (i % 89 == 7) {
      Record failed{t, i};
      failed.status = EIO;
      bytes += bytes_of(failed);
    }
    bytes += bytes_of(Record{t, i % 50 == 0 ? i + 3 : i});
  }
  const edgestamp_card_descriptor* driver = linux_counter_driver();
  edgestamp_card_event events[8];
  edgestamp_card_sample sample{};
  char error[256] = "";
  std::uint64_t allocated = 0;
  std::size_t written = 0;
  std::uint64_t delivered = 0;
  for (std::size_t k = 0; k < 400; ++k) {
    const std::size_t next = std::min(bytes.size(), written + 173 + (k * 31) % 700);
    if (next > written) {
      ASSERT_EQ(::write(fifo.writer(), bytes.data() + written, next - written),
                static_cast<ssize_t>(next - written));
    }
    written = next;
    sample.events = events;
    sample.event_capacity = 8;
    const std::uint64_t before = allocations();
    const int result = driver->read(fifo.card().get(), 0, &sample, 1, error, sizeof error);
    allocated += allocations() - before;
    ASSERT_NE(result, EDGESTAMP_CARD_READ_ERROR) << error;
    if (result == EDGESTAMP_CARD_READ_SAMPLE) delivered += sample.event_count;
  }
  EXPECT_GT(delivered, 0u);
  EXPECT_EQ(allocated, 0u);
}

}  // namespace
}  // namespace edgestamp::test
