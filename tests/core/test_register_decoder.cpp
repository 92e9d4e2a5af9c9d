#include "edgestamp/core/register_decoder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"

namespace edgestamp {
namespace {

// What a card of the given width latches for a true (unwrapped) value.
std::uint64_t latch(std::int64_t value, unsigned bits) {
  return static_cast<std::uint64_t>(value) & register_mask(bits);
}

std::int64_t pow2(unsigned bits) { return std::int64_t{1} << bits; }

// One sample of a true trajectory: unwrapped, as the estimator should see it.
struct TrueSample {
  std::int64_t ticks;
  std::int64_t count;
  std::vector<Event> events;
};

// A decoded sample with its events copied out, so results can be compared after the fact.
struct Decoded {
  std::int64_t ticks;
  std::int64_t count;
  std::vector<Event> events;
  std::uint32_t overflow_count;
};

Decoded decode(RegisterDecoder& decoder, std::uint64_t ticks_raw, std::uint64_t count_raw,
               const std::vector<RawEvent>& raw = {}, std::size_t capacity = 64,
               std::uint32_t overflow_count = 0) {
  std::vector<Event> out(capacity);
  const Sample s = decoder.decode(ticks_raw, count_raw, raw.data(), raw.size(), out.data(),
                                  out.size(), overflow_count);
  EXPECT_EQ(s.events, out.data());
  return {s.sample_ticks, s.sample_count, std::vector<Event>(s.events, s.events + s.event_count),
          s.overflow_count};
}

// Latches a true sample through registers of the given widths; `high_bits` is added above the
// register width to check that the decoder ignores whatever the card leaves there.
Decoded decode_true(RegisterDecoder& decoder, const TrueSample& sample,
                    std::uint64_t high_bits = 0) {
  const RegisterWidths w = decoder.widths();
  const std::uint64_t count_junk = high_bits & ~register_mask(w.counter_bits);
  const std::uint64_t ticks_junk = high_bits & ~register_mask(w.timestamp_bits);
  std::vector<RawEvent> raw;
  for (const Event& e : sample.events) {
    raw.push_back({latch(e.ticks, w.timestamp_bits) | ticks_junk,
                   latch(e.count, w.counter_bits) | count_junk});
  }
  return decode(decoder, latch(sample.ticks, w.timestamp_bits) | ticks_junk,
                latch(sample.count, w.counter_bits) | count_junk, raw);
}

void expect_same(const TrueSample& expected, const Decoded& actual, std::size_t index) {
  SCOPED_TRACE("sample " + std::to_string(index));
  ASSERT_EQ(actual.ticks, expected.ticks);
  ASSERT_EQ(actual.count, expected.count);
  ASSERT_EQ(actual.events.size(), expected.events.size());
  for (std::size_t i = 0; i < expected.events.size(); ++i) {
    ASSERT_EQ(actual.events[i].ticks, expected.events[i].ticks) << "event " << i;
    ASSERT_EQ(actual.events[i].count, expected.events[i].count) << "event " << i;
  }
}

// A short trajectory, relative to (0, 0), that moves the counter up and down and has events
// both right after one sample and right before the next.
std::vector<TrueSample> short_trajectory(std::int64_t ticks0, std::int64_t count0) {
  std::vector<TrueSample> samples;
  const std::int64_t period_ticks = 5000;
  std::int64_t count = count0;
  for (std::int64_t k = 0; k < 12; ++k) {
    TrueSample s{ticks0 + k * period_ticks, 0, {}};
    const std::int64_t direction = k < 7 ? 1 : -1;
    for (std::int64_t e = 0; e < k % 4; ++e) {
      count += direction;
      s.events.push_back({s.ticks - period_ticks + 1 + e * 1200, count});
    }
    s.count = count;
    samples.push_back(s);
  }
  return samples;
}

TEST(RegisterWidthsTest, AcceptsSixteenThirtyTwoAndSixtyFourBits) {
  for (unsigned counter_bits : {16u, 32u, 64u}) {
    for (unsigned timestamp_bits : {16u, 32u, 64u}) {
      EXPECT_NO_THROW(validate({counter_bits, timestamp_bits}));
      EXPECT_NO_THROW(RegisterDecoder({counter_bits, timestamp_bits}));
    }
  }
}

TEST(RegisterWidthsTest, InvalidWidthThrowsErrorNamingTheValue) {
  for (unsigned bad : {0u, 8u, 24u, 63u, 128u}) {
    try {
      RegisterDecoder decoder({bad, 32});
      ADD_FAILURE() << "counter_bits = " << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()),
                "counter_bits = " + std::to_string(bad) + ": must be 16, 32 or 64");
    }
    try {
      validate({32, bad});
      ADD_FAILURE() << "timestamp_bits = " << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()),
                "timestamp_bits = " + std::to_string(bad) + ": must be 16, 32 or 64");
    }
  }
}

TEST(RegisterHelpersTest, MaskAndSignExtensionAtEveryWidth) {
  EXPECT_EQ(register_mask(16), 0xFFFFu);
  EXPECT_EQ(register_mask(32), 0xFFFF'FFFFu);
  EXPECT_EQ(register_mask(64), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(sign_extend(0xFFFF, 16), -1);
  EXPECT_EQ(sign_extend(0x8000, 16), -32768);
  EXPECT_EQ(sign_extend(0x7FFF, 16), 32767);
  EXPECT_EQ(sign_extend(0xABCD'FFFF, 16), -1);
  EXPECT_EQ(sign_extend(0xFFFF'FFFF, 32), -1);
  EXPECT_EQ(sign_extend(0xFFFF'FFFF, 64), std::int64_t{0xFFFF'FFFF});
  EXPECT_EQ(sign_extend(std::numeric_limits<std::uint64_t>::max(), 64), -1);
}

// Wrapping behaviour is the same at every width below 64; run it at 16 and 32 bits.
class WrapTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(WrapTest, CounterWrapsGoingUpThroughTwoToTheBits) {
  const unsigned bits = GetParam();
  const std::int64_t quarter = pow2(bits - 2);
  RegisterDecoder decoder({bits, 32});
  for (std::int64_t k = 0; k < 10; ++k) {
    const std::int64_t count = 100 + k * quarter;  // passes 2^bits at k = 4 and 2^(bits+1)
    EXPECT_EQ(decode(decoder, 0, latch(count, bits)).count, count) << "k = " << k;
  }
}

TEST_P(WrapTest, CounterWrapsGoingDownThroughZero) {
  const unsigned bits = GetParam();
  const std::int64_t quarter = pow2(bits - 2);
  RegisterDecoder decoder({bits, 32});
  for (std::int64_t k = 0; k < 10; ++k) {
    const std::int64_t count = 100 - k * quarter;  // passes 0 at k = 1 and -2^bits at k = 5
    EXPECT_EQ(decode(decoder, 0, latch(count, bits)).count, count) << "k = " << k;
  }
}

TEST_P(WrapTest, CounterWrapsInsideAnEventBatchBothWays) {
  const unsigned bits = GetParam();
  const std::int64_t quarter = pow2(bits - 2);
  RegisterDecoder decoder({bits, 32});
  decode(decoder, 0, 100);
  // Six quarter-range steps up (through 2^bits), then ten down (through 0 and -2^bits).
  auto up_count = [&](std::int64_t i) { return 100 + i * quarter; };
  auto down_count = [&](std::int64_t i) { return 100 + (6 - i) * quarter; };
  std::vector<RawEvent> up, down;
  for (std::int64_t i = 1; i <= 6; ++i) up.push_back({latch(i, 32), latch(up_count(i), bits)});
  for (std::int64_t i = 1; i <= 10; ++i) {
    down.push_back({latch(100 + i, 32), latch(down_count(i), bits)});
  }
  const Decoded d_up = decode(decoder, 100, latch(up_count(6), bits), up);
  const Decoded d_down = decode(decoder, 200, latch(down_count(10), bits), down);
  ASSERT_EQ(d_up.events.size(), 6u);
  ASSERT_EQ(d_down.events.size(), 10u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(d_up.events[i].count, up_count(static_cast<std::int64_t>(i) + 1));
  }
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(d_down.events[i].count, down_count(static_cast<std::int64_t>(i) + 1));
  }
  EXPECT_EQ(d_up.count, 100 + 6 * quarter);
  EXPECT_EQ(d_down.count, 100 - 4 * quarter);
}

TEST_P(WrapTest, TimestampWrapsBetweenSamples) {
  const unsigned bits = GetParam();
  // Three quarters of a wrap per period: more than a signed difference could represent.
  const std::int64_t period_ticks = 3 * pow2(bits - 2);
  RegisterDecoder decoder({32, bits});
  for (std::int64_t k = 0; k < 10; ++k) {
    const std::int64_t ticks = 1000 + k * period_ticks;
    EXPECT_EQ(decode(decoder, latch(ticks, bits), 0).ticks, ticks) << "k = " << k;
  }
}

TEST_P(WrapTest, TimestampWrapsBetweenAnEventAndItsSample) {
  const unsigned bits = GetParam();
  const std::int64_t wrap = pow2(bits);
  RegisterDecoder decoder({32, bits});
  EXPECT_EQ(decode(decoder, latch(wrap - 100, bits), 0).ticks, wrap - 100);
  // Events just before the wrap, exactly at it, and at the sample instant itself.
  const Decoded d = decode(decoder, 50, 3, {{latch(wrap - 10, bits), 1}, {0, 2}, {50, 3}});
  EXPECT_EQ(d.ticks, wrap + 50);
  ASSERT_EQ(d.events.size(), 3u);
  EXPECT_EQ(d.events[0].ticks, wrap - 10);
  EXPECT_EQ(d.events[1].ticks, wrap);
  EXPECT_EQ(d.events[2].ticks, wrap + 50);
  // A period of 0.9 wraps, with one event right after the previous sample and one right
  // before this one. Both are more than half a wrap from one of the two samples, so only
  // unwrapping each from its own sample places both correctly.
  const std::int64_t period_ticks = wrap / 10 * 9;
  const std::int64_t ticks = wrap + 50 + period_ticks;
  const Decoded late = decode(decoder, latch(ticks, bits), 5,
                              {{latch(wrap + 51, bits), 4}, {latch(ticks - 1, bits), 5}});
  EXPECT_EQ(late.ticks, ticks);
  ASSERT_EQ(late.events.size(), 2u);
  EXPECT_EQ(late.events[0].ticks, wrap + 51);
  EXPECT_EQ(late.events[1].ticks, ticks - 1);
}

TEST_P(WrapTest, StartJustBeforeAWrapGivesTheSameDifferencesAsFarFromIt) {
  const unsigned bits = GetParam();
  const std::int64_t wrap = pow2(bits);
  struct Origin {
    std::int64_t ticks, count;
  };
  // Far from any wrap; just below the raw wrap of both registers; just below the counter's
  // sign boundary, which is where its first reading wraps.
  const Origin origins[] = {{1000, 1000}, {wrap - 3, -3}, {wrap - 3, wrap / 2 - 3}};
  std::vector<std::vector<Decoded>> runs;
  for (const Origin& origin : origins) {
    RegisterDecoder decoder({bits, bits});
    std::vector<Decoded> run;
    for (const TrueSample& s : short_trajectory(origin.ticks, origin.count)) {
      run.push_back(decode_true(decoder, s));
    }
    runs.push_back(run);
  }
  const std::vector<TrueSample> reference = short_trajectory(0, 0);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Decoded& first = runs[r].front();
    for (std::size_t k = 0; k < reference.size(); ++k) {
      SCOPED_TRACE("origin " + std::to_string(r) + ", sample " + std::to_string(k));
      const Decoded& d = runs[r][k];
      EXPECT_EQ(d.ticks - first.ticks, reference[k].ticks);
      EXPECT_EQ(d.count - first.count, reference[k].count);
      ASSERT_EQ(d.events.size(), reference[k].events.size());
      for (std::size_t i = 0; i < d.events.size(); ++i) {
        EXPECT_EQ(d.events[i].ticks - first.ticks, reference[k].events[i].ticks);
        EXPECT_EQ(d.events[i].count - first.count, reference[k].events[i].count);
      }
    }
  }
}

TEST_P(WrapTest, BitsAboveTheRegisterWidthAreIgnored) {
  const unsigned bits = GetParam();
  RegisterDecoder clean({bits, bits});
  RegisterDecoder dirty({bits, bits});
  std::uint64_t junk = 0xDEAD'BEEF'CAFE'F00Du;
  for (const TrueSample& s : short_trajectory(pow2(bits) - 7, -2)) {
    junk = junk * 6364136223846793005u + 1442695040888963407u;  // changes every sample
    const Decoded a = decode_true(clean, s);
    const Decoded b = decode_true(dirty, s, junk);
    EXPECT_EQ(b.ticks, a.ticks);
    EXPECT_EQ(b.count, a.count);
    ASSERT_EQ(b.events.size(), a.events.size());
    for (std::size_t i = 0; i < a.events.size(); ++i) {
      EXPECT_EQ(b.events[i].ticks, a.events[i].ticks);
      EXPECT_EQ(b.events[i].count, a.events[i].count);
    }
  }
}

TEST_P(WrapTest, FirstCounterReadingIsSignExtendedAndFirstTimestampIsUnsigned) {
  const unsigned bits = GetParam();
  const std::uint64_t mask = register_mask(bits);
  RegisterDecoder decoder({bits, bits});
  const Decoded d = decode(decoder, mask, mask);
  EXPECT_EQ(d.count, -1);
  EXPECT_EQ(d.ticks, static_cast<std::int64_t>(mask));
  decoder.reset();
  EXPECT_EQ(decode(decoder, 0, mask / 2 + 1).count, -pow2(bits - 1));
  decoder.reset();
  EXPECT_EQ(decode(decoder, 0, mask / 2).count, pow2(bits - 1) - 1);
}

INSTANTIATE_TEST_SUITE_P(SixteenAndThirtyTwoBits, WrapTest, ::testing::Values(16u, 32u),
                         [](const auto& param_info) {
                           return std::to_string(param_info.param) + "bits";
                         });

TEST(RegisterDecoderTest, SixtyFourBitRegistersPassThrough) {
  RegisterDecoder decoder({64, 64});
  const std::int64_t t0 = 0x0123'4567'89AB'CDEF;
  const std::int64_t c0 = 1'000'000'000'000'000;
  Decoded d = decode(decoder, latch(t0, 64), latch(c0, 64), {{latch(t0 - 7, 64), latch(c0, 64)}});
  EXPECT_EQ(d.ticks, t0);
  EXPECT_EQ(d.count, c0);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].ticks, t0 - 7);
  EXPECT_EQ(d.events[0].count, c0);
  d = decode(decoder, latch(t0 + 1000, 64), latch(-2, 64),
             {{latch(t0 + 10, 64), latch(c0 + 5, 64)}, {latch(t0 + 20, 64), latch(-2, 64)}});
  EXPECT_EQ(d.ticks, t0 + 1000);
  EXPECT_EQ(d.count, -2);
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].ticks, t0 + 10);
  EXPECT_EQ(d.events[0].count, c0 + 5);
  EXPECT_EQ(d.events[1].ticks, t0 + 20);
  EXPECT_EQ(d.events[1].count, -2);
  decoder.reset();
  EXPECT_EQ(decode(decoder, 0, latch(-1, 64)).count, -1);
}

TEST(RegisterDecoderTest, CounterOriginIsTheOldestEventOfTheFirstBatch) {
  // Decoded from the sample (32768 raw = -32768) the events would come out near -32768;
  // decoded from the first event they start at +32767, as the card counted.
  RegisterDecoder decoder({16, 16});
  const Decoded d = decode(decoder, 100, 32768, {{90, 32767}, {95, 32768}});
  ASSERT_EQ(d.events.size(), 2u);
  EXPECT_EQ(d.events[0].count, 32767);
  EXPECT_EQ(d.events[1].count, 32768);
  EXPECT_EQ(d.count, 32768);
}

TEST(RegisterDecoderTest, ResetSetsANewOrigin) {
  RegisterDecoder decoder({16, 16});
  decode(decoder, 60000, 30000);
  EXPECT_EQ(decode(decoder, 1000, 40000).count, 40000);  // unwrapped from 30000
  decoder.reset();
  const Decoded d = decode(decoder, 1000, 40000);  // a fresh origin, sign-extended
  EXPECT_EQ(d.count, 40000 - 65536);
  EXPECT_EQ(d.ticks, 1000);
}

TEST(RegisterDecoderTest, EventsBeyondCapacityAreCountedAsOverflow) {
  RegisterDecoder decoder({16, 16});
  decode(decoder, 0, 0);
  // Steps of 12000 counts: skipping the two dropped events would be a jump of 36000, more
  // than half the register, so the counter would come out wrong if they were not walked.
  std::vector<RawEvent> raw;
  for (std::int64_t i = 1; i <= 6; ++i) raw.push_back({latch(i * 100, 16), latch(i * 12000, 16)});
  const Decoded d = decode(decoder, 1000, latch(72000, 16), raw, 4, 3);
  EXPECT_EQ(d.overflow_count, 3u + 2u);
  ASSERT_EQ(d.events.size(), 4u);
  for (std::int64_t i = 3; i <= 6; ++i) {
    EXPECT_EQ(d.events[static_cast<std::size_t>(i - 3)].ticks, i * 100);
    EXPECT_EQ(d.events[static_cast<std::size_t>(i - 3)].count, i * 12000);
  }
  EXPECT_EQ(d.count, 72000);

  // No room at all: every event is counted as lost, and the sample is still decoded.
  raw = {{1100, latch(80000, 16)}, {1200, latch(90000, 16)}};
  Sample s = decoder.decode(2000, latch(90000, 16), raw.data(), raw.size(), nullptr, 0, 0);
  EXPECT_EQ(s.event_count, 0u);
  EXPECT_EQ(s.overflow_count, 2u);
  EXPECT_EQ(s.sample_count, 90000);
  EXPECT_EQ(s.sample_ticks, 2000);

  // A loss too large for uint32 saturates instead of wrapping to a small number.
  s = decoder.decode(3000, latch(90000, 16), raw.data(), raw.size(), nullptr, 0,
                     std::numeric_limits<std::uint32_t>::max() - 1);
  EXPECT_EQ(s.overflow_count, std::numeric_limits<std::uint32_t>::max());
}

// A long walk of single counts, each step +1 or -1, with random gaps, sampled at random
// periods up to almost one wrap, decoded through 16-bit registers, must come back exactly.
TEST(RegisterDecoderTest, RandomWalkThroughSixteenBitRegistersReproducesTheOriginal) {
  std::mt19937_64 rng(20240611);
  std::uniform_int_distribution<std::int64_t> period_dist(1, 65535);
  std::uniform_int_distribution<std::size_t> events_dist(0, 16);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  const std::size_t sample_count = 60000;
  std::int64_t ticks = std::uniform_int_distribution<std::int64_t>(0, 65535)(rng);
  std::int64_t count = std::uniform_int_distribution<std::int64_t>(-32767, 32766)(rng);
  // (one step inside the 16-bit range: the first event, one count away, fixes the origin)
  std::int64_t min_count = count;
  std::int64_t max_count = count;
  std::vector<TrueSample> samples;
  for (std::size_t k = 0; k < sample_count; ++k) {
    // Mostly up, then wandering, then mostly down, so the counter wraps many times both ways.
    const double p_up = k < 30000 ? 0.9 : k < 35000 ? 0.5 : 0.1;
    // The first sample fixes the time origin, so it stays inside the register's range.
    const std::int64_t period_ticks = period_dist(rng);
    TrueSample s{k == 0 ? ticks : ticks + period_ticks, 0, {}};
    std::vector<std::int64_t> offsets(events_dist(rng));
    for (std::int64_t& offset : offsets) {
      offset = std::uniform_int_distribution<std::int64_t>(1, period_ticks)(rng);
    }
    std::sort(offsets.begin(), offsets.end());
    for (std::int64_t offset : offsets) {
      count += unit(rng) < p_up ? 1 : -1;
      min_count = std::min(min_count, count);
      max_count = std::max(max_count, count);
      s.events.push_back({s.ticks - period_ticks + offset, count});
    }
    s.count = count;
    ticks = s.ticks;
    samples.push_back(s);
  }
  ASSERT_GT(max_count - min_count, 2 * 65536) << "the walk must wrap the counter";

  RegisterDecoder decoder({16, 16});
  for (std::size_t k = 0; k < samples.size(); ++k) {
    ASSERT_NO_FATAL_FAILURE(expect_same(samples[k], decode_true(decoder, samples[k]), k));
  }
}

}  // namespace
}  // namespace edgestamp
