// Issue 6, "Bad input", events: what every strategy of the loaded plugin does with event
// streams a real card can deliver when something is wrong (a glitching latch, a FIFO that
// overflows, registers that wrap, a controller that stalls). Raw registers go through the
// RegisterDecoder as in the host. Every estimate must be finite; what cannot be trusted is
// flagged in its status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "finite_estimate.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 1e6;
constexpr std::int64_t kPeriod = 1000;  // ticks per sample: 1 kHz
constexpr std::int64_t kEventEvery = 100;

// The plugin's strategies side by side, in counts (rad_per_count 1): naive differencing,
// time stamping without and with skip.
class BadInputEvents : public ::testing::Test {
 protected:
  void SetUp() override { create(Axis{kClockHz, 1.0}); }

  void create(const Axis& axis) {
    plugin_ = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
    estimators_.clear();
    estimators_.push_back(plugin_->create("naive", "naive_difference", axis, {}));
    estimators_.push_back(plugin_->create("ts", "time_stamping", axis, {}));
    estimators_.push_back(
        plugin_->create("ts3", "time_stamping", axis, {{"events", "5"}, {"skip", "3"}}));
  }

  // One sample through every estimator; every result must be finite.
  const std::vector<Estimate>& update(std::int64_t sample_ticks, std::int64_t sample_count,
                                      const std::vector<Event>& events,
                                      std::uint32_t overflow = 0) {
    const Sample s{sample_ticks,
                   sample_count,
                   events.empty() ? nullptr : events.data(),
                   static_cast<std::uint32_t>(events.size()),
                   overflow,
                   0,
                   0};
    out_.clear();
    for (auto& estimator : estimators_) {
      out_.push_back(estimator->update(s));
      EXPECT_TRUE(test::all_finite(out_.back())) << "at tick " << sample_ticks;
    }
    return out_;
  }

  // Clean motion at +1 count every 100 ticks: sample k holds the events in ((k-1)P, kP].
  static std::vector<Event> ramp_events(std::int64_t k) {
    std::vector<Event> events;
    for (std::int64_t t = (k - 1) * kPeriod + kEventEvery; t <= k * kPeriod; t += kEventEvery) {
      events.push_back({t, t / kEventEvery});
    }
    return events;
  }
  void ramp(std::int64_t from, std::int64_t to) {
    for (std::int64_t k = from; k < to; ++k)
      update(k * kPeriod, k * kPeriod / kEventEvery, k > 0 ? ramp_events(k) : std::vector<Event>{});
  }
  // Time stamping (both) back to a clean, valid estimate of the ramp (10000 counts/s).
  void expect_time_stamping_clean() {
    for (std::size_t i = 1; i < out_.size(); ++i) {
      EXPECT_EQ(out_[i].status, status::kValid) << i << ": " << status::describe(out_[i].status);
      EXPECT_NEAR(out_[i].velocity, 10000.0, 1e-6) << i;
    }
  }

  std::shared_ptr<PluginLibrary> plugin_;
  std::vector<std::unique_ptr<Estimator>> estimators_;
  std::vector<Estimate> out_;
};

TEST_F(BadInputEvents, TimeStampsGoingBackwardsAreRejectedAndFlagged) {
  ramp(0, 20);
  std::vector<Event> events = ramp_events(20);
  events[4].ticks = events[2].ticks - 1;  // a latch glitch: older than the event before it
  update(20 * kPeriod, 200, events);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 1u) << i;
    EXPECT_EQ(out_[i].status & (status::kValid | status::kBadInput),
              status::kValid | status::kBadInput)
        << status::describe(out_[i].status);
    EXPECT_NEAR(out_[i].velocity, 10000.0, 1e-6);  // the other nine events carry the fit
  }
  ramp(21, 22);
  expect_time_stamping_clean();
}

TEST_F(BadInputEvents, DuplicatedEventsAreRejectedAndFlagged) {
  ramp(0, 20);
  std::vector<Event> events = ramp_events(20);
  events.insert(events.begin() + 3, events[3]);  // the same transition latched twice
  const Event last_of_previous = ramp_events(19).back();
  events.insert(events.begin(), last_of_previous);  // a FIFO entry read again
  update(20 * kPeriod, 200, events);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 2u) << i;
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
    EXPECT_TRUE(out_[i].status & status::kValid);
    EXPECT_NEAR(out_[i].velocity, 10000.0, 1e-6);
  }
  ramp(21, 22);
  expect_time_stamping_clean();
}

TEST_F(BadInputEvents, CountsJumpingByMoreThanOnePerEventAreFlagged) {
  ramp(0, 20);
  std::vector<Event> events = ramp_events(20);
  for (std::size_t j = 5; j < events.size(); ++j) events[j].count += 3;  // 3 edges unlatched
  update(20 * kPeriod, 203, events);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 0u) << i;  // the edges themselves are real
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
    EXPECT_TRUE(out_[i].status & status::kValid);
  }
}

TEST_F(BadInputEvents, EventsAfterTheSampleInstantAreRejected) {
  ramp(0, 20);
  std::vector<Event> events = ramp_events(20);
  events.push_back({20 * kPeriod + 50, 201});  // latched after the sample it came with
  update(20 * kPeriod, 201, events);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 1u) << i;
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
  }
}

TEST_F(BadInputEvents, AnEventAfterItsSampleInRawRegistersIsRejectedNotUnwrappedAsNew) {
  // The decoder puts every event in (sample - one wrap, sample]: an event after its sample
  // becomes one a whole wrap old, which the estimators refuse as going back in time.
  RegisterDecoder decoder({32, 32});
  std::vector<Event> decoded(64);
  for (std::int64_t k = 0; k < 21; ++k) {
    std::vector<RawEvent> raw;
    if (k > 0) {
      for (const Event& e : ramp_events(k)) {
        raw.push_back({static_cast<std::uint64_t>(e.ticks), static_cast<std::uint64_t>(e.count)});
      }
    }
    if (k == 20) raw.push_back({20 * kPeriod + 5, 201});
    const Sample s = decoder.decode(static_cast<std::uint64_t>(k * kPeriod),
                                    static_cast<std::uint64_t>(k == 20 ? 201 : k * 10), raw.data(),
                                    raw.size(), decoded.data(), decoded.size(), 0);
    update(s.sample_ticks, s.sample_count, std::vector<Event>(s.events, s.events + s.event_count));
  }
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 1u) << i;
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
    EXPECT_TRUE(out_[i].status & status::kValid);
  }
}

TEST_F(BadInputEvents, ASampleTickBeforeItsEventsRejectsThemAndOneGoingBackIsNotValid) {
  ramp(0, 20);
  // The sample instant was latched 600 ticks early: 6 of its 10 events come after it.
  update(20 * kPeriod - 600, 200, ramp_events(20));
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(out_[i].events_rejected, 6u) << i;
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
    EXPECT_GE(out_[i].position, 200.0);  // the counter at the sample still bounds it
    EXPECT_LE(out_[i].position, 201.0);
  }
  // Before the previous sample: time went backwards, nothing is valid, the last is held.
  const std::vector<Estimate> before = out_;
  update(18 * kPeriod, 200, {});
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out_[i].status, status::kBadInput) << i << ": " << status::describe(out_[i].status);
    EXPECT_EQ(out_[i].position, before[i].position) << i;
    EXPECT_EQ(out_[i].velocity, before[i].velocity) << i;
  }
}

TEST_F(BadInputEvents, FifoOverflowIsFlaggedEventsLostOnEveryStrategy) {
  ramp(0, 20);
  std::vector<Event> events = ramp_events(20);
  events.erase(events.begin(), events.begin() + 4);  // the card dropped the 4 oldest
  update(20 * kPeriod, 200, events, 4);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(out_[i].status & status::kEventsLost)
        << i << ": " << status::describe(out_[i].status);
    EXPECT_TRUE(out_[i].status & status::kValid) << i;
    EXPECT_FALSE(out_[i].status & status::kBadInput) << i;  // the jump is explained
  }
  ramp(21, 22);
  for (std::size_t i = 1; i < 3; ++i) EXPECT_NEAR(out_[i].velocity, 10000.0, 1e-6) << i;
}

TEST_F(BadInputEvents, ASimulatedCardWithATinyFifoFlagsEveryLossyEstimate) {
  const ConfigNode card = ConfigNode::from_string(R"(
lines: 1000
duration_s: 0.2
fifo_depth: 2
profile: {type: constant_velocity, velocity_rad_s: 20}
)",
                                                  "card.yaml");
  auto counter_card = make_card(card);
  const CardProperties p = counter_card->properties();
  create(Axis{p.clock_hz, 2.0 * M_PI / p.counts_per_rev});
  RegisterDecoder decoder(p.widths);
  std::vector<Event> decoded(64);
  RawBatch batch;
  int lossy = 0;
  while (counter_card->next(batch)) {
    const Sample s =
        decoder.decode(batch.sample_ticks_raw, batch.sample_count_raw, batch.events.data(),
                       batch.events.size(), decoded.data(), decoded.size(), batch.overflow_count);
    update(s.sample_ticks, s.sample_count, std::vector<Event>(s.events, s.events + s.event_count),
           s.overflow_count);
    if (batch.overflow_count == 0) continue;
    ++lossy;
    for (const Estimate& e : out_) {
      EXPECT_TRUE(e.status & status::kEventsLost) << status::describe(e.status);
    }
    // Lost events do not bend the fit: the kept ones are still real edges (the encoder's
    // own errors, averaged over fewer events, are what is left).
    if (batch.sequence > 10) {
      EXPECT_NEAR(out_[1].velocity, 20.0, 2.0) << batch.sequence;
    }
  }
  EXPECT_GT(lossy, 100);
}

TEST_F(BadInputEvents, ExtremeScalesNeverGiveInfinityOrNaN) {
  // Legal axes whose products overflow: a huge resolution unit, a clock so fast that a
  // period squared underflows to zero.
  for (const Axis axis : {Axis{kClockHz, 1e300}, Axis{1e300, 1.0}}) {
    create(axis);
    for (std::int64_t k = 0; k < 5; ++k) {
      update(k * kPeriod, k * 1'000'000'000LL, {});  // a counter racing ahead
    }
    for (const Estimate& e : out_) {
      EXPECT_TRUE(e.status & status::kBadInput || std::isfinite(e.velocity))
          << status::describe(e.status);
    }
  }
}

// Registers starting just below a wrap decode to the same motion as registers far from it.
class BadInputEventsWrap : public BadInputEvents, public ::testing::WithParamInterface<unsigned> {
 protected:
  // Up 1500 events, then down: crosses the counter wrap both ways, and at 16 bits the time
  // stamp register wraps every 65 samples.
  std::vector<std::vector<Estimate>> run(std::uint64_t counter_offset,
                                         std::uint64_t timestamp_offset) {
    const unsigned bits = GetParam();
    const std::uint64_t mask = register_mask(bits);
    RegisterDecoder decoder({bits, bits});
    std::vector<Event> decoded(64);
    std::vector<std::vector<Estimate>> results;
    std::int64_t count = 0;
    std::int64_t next_event = kEventEvery / 2;
    std::int64_t events_done = 0;
    create(Axis{kClockHz, 1.0});
    for (std::int64_t k = 0; k < 300; ++k) {
      std::vector<RawEvent> raw;
      for (; next_event <= k * kPeriod; next_event += kEventEvery, ++events_done) {
        count += events_done < 1500 ? 1 : -1;
        raw.push_back({(static_cast<std::uint64_t>(next_event) + timestamp_offset) & mask,
                       (static_cast<std::uint64_t>(count) + counter_offset) & mask});
      }
      const Sample s =
          decoder.decode((static_cast<std::uint64_t>(k * kPeriod) + timestamp_offset) & mask,
                         (static_cast<std::uint64_t>(count) + counter_offset) & mask, raw.data(),
                         raw.size(), decoded.data(), decoded.size(), 0);
      results.push_back(update(s.sample_ticks, s.sample_count,
                               std::vector<Event>(s.events, s.events + s.event_count)));
    }
    return results;
  }
};

TEST_P(BadInputEventsWrap, CounterAndTimeStampWrapsChangeNothing) {
  const std::uint64_t wrap = register_mask(GetParam()) + 1;
  const auto far = run(0, 0);
  const auto near = run(wrap - 1000, wrap - 50 * kPeriod);  // both wrap within 100 samples
  ASSERT_EQ(far.size(), near.size());
  for (std::size_t k = 0; k < far.size(); ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      ASSERT_EQ(near[k][i].status, far[k][i].status) << k << "/" << i;
      ASSERT_EQ(near[k][i].velocity, far[k][i].velocity) << k << "/" << i;
      ASSERT_EQ(near[k][i].acceleration, far[k][i].acceleration) << k << "/" << i;
      // The decoder's origin is the first reading, sign-extended: 1000 counts below zero.
      ASSERT_NEAR(near[k][i].position, far[k][i].position - 1000.0, 1e-9) << k << "/" << i;
    }
  }
  EXPECT_EQ(far[299][1].status, status::kValid);
}

INSTANTIATE_TEST_SUITE_P(Bits, BadInputEventsWrap, ::testing::Values(16u, 32u),
                         [](const ::testing::TestParamInfo<unsigned>& param) {
                           return std::to_string(param.param) + "Bit";
                         });

TEST_F(BadInputEvents, AWrapMissedBecauseTheControllerStalledIsFlagged) {
  // 16-bit time stamps at 1 MHz wrap every 65.5 ms. The controller stalls for 70 ms, so the
  // decoder, which can only see the time modulo one wrap, reads 4.5 ms; the events of the
  // stall land in two different wraps.
  RegisterDecoder decoder({32, 16});
  std::vector<Event> decoded(64);
  std::int64_t count = 0;
  std::int64_t next_event = 2000;
  const auto sample = [&](std::int64_t ticks) {
    std::vector<RawEvent> raw;
    for (; next_event <= ticks; next_event += 2000) {
      raw.push_back(
          {static_cast<std::uint64_t>(next_event) & 0xFFFF, static_cast<std::uint64_t>(++count)});
    }
    const Sample s = decoder.decode(static_cast<std::uint64_t>(ticks) & 0xFFFF,
                                    static_cast<std::uint64_t>(count), raw.data(), raw.size(),
                                    decoded.data(), decoded.size(), 0);
    return update(s.sample_ticks, s.sample_count,
                  std::vector<Event>(s.events, s.events + s.event_count));
  };
  std::int64_t t = 0;
  for (; t <= 100 * kPeriod; t += kPeriod) sample(t);
  t += 69 * kPeriod;  // the stall: 70 periods since the last sample
  sample(t);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(out_[i].status & status::kBadInput)
        << i << ": " << status::describe(out_[i].status);
  }
  for (int k = 0; k < 100; ++k) sample(t += kPeriod);  // and everything stays finite after it
  for (std::size_t i = 1; i < 3; ++i) EXPECT_NEAR(out_[i].velocity, 500.0, 1e-6) << i;
}

TEST_F(BadInputEvents, TwoHoursOfStandstillStayBoundedThenMotionIsTrackedAgain) {
  // 20 MHz capture clock, 32-bit registers (a wrap every 215 s), 100 Hz controller.
  constexpr double kClock = 20e6;
  constexpr std::uint64_t kTicks = 200'000;
  create(Axis{kClock, 1.0});
  RegisterDecoder decoder({32, 32});
  std::vector<Event> decoded(64);
  std::uint64_t t = 0;
  std::int64_t count = 0;
  const auto sample = [&](const std::vector<RawEvent>& raw) {
    const Sample s = decoder.decode(t & 0xFFFFFFFFu, static_cast<std::uint64_t>(count), raw.data(),
                                    raw.size(), decoded.data(), decoded.size(), 0);
    return update(s.sample_ticks, s.sample_count,
                  std::vector<Event>(s.events, s.events + s.event_count));
  };
  const auto move = [&](int samples) {  // 10 counts per sample
    for (int k = 0; k < samples; ++k) {
      std::vector<RawEvent> raw;
      for (int j = 1; j <= 10; ++j) {
        raw.push_back({(t + static_cast<std::uint64_t>(j) * kTicks / 10) & 0xFFFFFFFFu,
                       static_cast<std::uint64_t>(++count)});
      }
      t += kTicks;
      sample(raw);
    }
  };
  move(50);
  const std::uint64_t hours = 2 * 3600 * 100;
  for (std::uint64_t k = 0; k < hours; ++k) {
    t += kTicks;
    sample({});
    if (k % 36000 != 35999) continue;  // every 6 minutes
    const double dt_s = static_cast<double>(k + 1) / 100.0;
    for (std::size_t i = 1; i < 3; ++i) {
      EXPECT_LE(std::fabs(out_[i].velocity), 1.0 / dt_s * (1.0 + 1e-9)) << k;
      EXPECT_TRUE(out_[i].status & status::kStandstillBound) << k;
      EXPECT_TRUE(out_[i].status & status::kValid) << k;
      EXPECT_GE(out_[i].position, static_cast<double>(count));
      EXPECT_LE(out_[i].position, static_cast<double>(count) + 1.0);
    }
    EXPECT_EQ(out_[0].velocity, 0.0);
  }
  move(20);  // the fit window refills with fresh edges
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(out_[i].velocity, 1000.0, 1e-6) << i << ": " << status::describe(out_[i].status);
  }
}

TEST_F(BadInputEvents, AnAxisReappearingAfterAGapHasItsCountJumpFlagged) {
  ramp(0, 20);
  // Nothing for 10 s (a cable unplugged), then samples again with the counter far ahead and
  // none of the events in between.
  const std::int64_t back = 20 * kPeriod + 10'000'000;
  update(back, 5000, {});
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_TRUE(out_[i].status & status::kBadInput) << status::describe(out_[i].status);
    EXPECT_GE(out_[i].position, 5000.0);
    EXPECT_LE(out_[i].position, 5001.0);
    EXPECT_LE(std::fabs(out_[i].velocity), 1.0 / 10.0 * (1.0 + 1e-9));  // 1 count per 10 s
  }
}

}  // namespace
}  // namespace edgestamp
