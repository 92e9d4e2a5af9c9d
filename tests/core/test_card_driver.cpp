// The host side of the card-driver ABI: what it refuses before reading, what it refuses while
// reading, and that a well-behaved driver's registers arrive exactly as the driver wrote them.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::unique_ptr<CounterCard> fixture(std::vector<Parameter> params,
                                     DriverCardOptions options = {}) {
  return open_driver_card(EDGESTAMP_TEST_CARD_DRIVER, params, options);
}

TEST(CardDriver, ALibraryWithoutTheEntryPointIsRefusedNamingTheSymbol) {
  const std::string e = error_of([] { CardDriverLibrary::open(EDGESTAMP_TEST_NOT_A_PLUGIN); });
  EXPECT_NE(e.find("no symbol 'edgestamp_card_v1': not an edgestamp card driver"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(CardDriver, AnEstimatorPluginGivenAsDriverIsNamedAsSuch) {
  const std::string e = error_of([] { CardDriverLibrary::open(EDGESTAMP_PLUGIN_PATH); });
  EXPECT_NE(e.find("is an estimator plugin"), std::string::npos) << e;
}

TEST(CardDriver, ADriverOfAnotherCardAbiIsRefusedWithBothVersions) {
  const std::string e = error_of([] { CardDriverLibrary::open(EDGESTAMP_TEST_CARD_ABI99); });
  EXPECT_NE(e.find("was built for edgestamp card ABI 99, this host speaks card ABI 1"),
            std::string::npos)
      << e;
}

TEST(CardDriver, AMissingFileIsOneLineNamingIt) {
  const std::string e = error_of([] { CardDriverLibrary::open("/nonexistent/driver.so"); });
  EXPECT_EQ(e, "card driver '/nonexistent/driver.so': no such file");
}

TEST(CardDriver, TheDriversOwnParameterMessageReachesTheUser) {
  const std::string e = error_of([] { fixture({{"speed", "3"}}); });
  EXPECT_NE(e.find("speed: 3: not a parameter of the fixture driver"), std::string::npos) << e;
  const std::string open = error_of([] { fixture({{"mode", "open_error"}}); });
  EXPECT_NE(open.find("device /dev/fixture0: no such device"), std::string::npos) << open;
}

TEST(CardDriver, AnAxisBeyondTheCardIsRefusedWithTheRange) {
  DriverCardOptions options;
  options.axis = 2;
  const std::string e = error_of([&] { fixture({{"axes", "2"}}, options); });
  EXPECT_NE(e.find("card.axis 2: the card has 2 axes (0..1)"), std::string::npos) << e;
}

TEST(CardDriver, RegistersArriveExactlyAsTheDriverWroteThem) {
  const auto card = fixture({{"counts_per_sample", "2.5"}, {"samples", "4"}});
  EXPECT_EQ(card->properties().clock_hz, 1e6);
  EXPECT_EQ(card->properties().fifo_depth, 16u);
  RawBatch batch;
  std::vector<std::size_t> events;
  while (card->next(batch)) {
    events.push_back(batch.events.size());
    EXPECT_EQ(batch.sample_ticks_raw, batch.sequence * 1000);
    ASSERT_TRUE(batch.truth.has_value());
  }
  EXPECT_FALSE(card->stalled());
  // Counts floor(2.5 k): 0, 2, 5, 7 -> 0, 2, 3, 2 new events.
  EXPECT_EQ(events, (std::vector<std::size_t>{0, 2, 3, 2}));
  EXPECT_EQ(batch.sample_count_raw, 7u);
}

TEST(CardDriver, TheAxesOfOneCardShareOneReadPerSample) {
  DriverCardOptions second;
  second.axis = 1;
  const auto a0 = fixture({{"axes", "2"}, {"samples", "3"}});
  const auto a1 = fixture({{"axes", "2"}, {"samples", "3"}}, second);
  RawBatch b0, b1;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(a1->next(b1));  // either axis may ask first
    ASSERT_TRUE(a0->next(b0));
    EXPECT_EQ(b0.sequence, b1.sequence);
    EXPECT_EQ(b0.sample_ticks_raw, b1.sample_ticks_raw);
  }
  EXPECT_FALSE(a0->next(b0));
  // The driver was read three times, not six: its own counter says so.
  EXPECT_EQ(a0->statistics(), "fixture: 3 samples read");
}

TEST(CardDriver, AReadReportingMoreEventsThanItsFifoStopsTheCardWithOneLine) {
  const auto card = fixture({{"mode", "too_many_events"}, {"bad_sample", "2"}});
  RawBatch batch;
  ASSERT_TRUE(card->next(batch));
  ASSERT_TRUE(card->next(batch));
  const std::string e = error_of([&] { card->next(batch); });
  EXPECT_NE(e.find("axis 0: read() reported 17 events, but the FIFO it described holds 16 "
                   "(fifo_depth) (card_abi.h): stopping"),
            std::string::npos)
      << e;
}

TEST(CardDriver, AReadErrorCarriesTheDriversMessage) {
  const auto card = fixture({{"mode", "read_error"}, {"bad_sample", "0"}});
  RawBatch batch;
  const std::string e = error_of([&] { card->next(batch); });
  EXPECT_NE(e.find("read failed: encoder cable unplugged"), std::string::npos) << e;
}

TEST(CardDriver, APacingDriverWithoutSamplesIsStalledNotEnded) {
  DriverCardOptions options;
  options.paced_by_driver = true;
  options.stall_timeout_s = 0.02;
  const auto card = fixture({{"mode", "stall"}, {"bad_sample", "2"}}, options);
  RawBatch batch;
  ASSERT_TRUE(card->next(batch));
  ASSERT_TRUE(card->next(batch));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(card->next(batch));
  EXPECT_TRUE(card->stalled());
  // The read waited about the stall timeout: long enough to be a wait, bounded.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(CardDriver, PacedByDriverNeedsADriverThatPaces) {
  DriverCardOptions options;
  options.paced_by_driver = true;
  const std::string e = error_of([&] { fixture({}, options); });
  EXPECT_NE(e.find("card.paced_by: driver, but card driver"), std::string::npos) << e;
}

TEST(CardDriver, MaxSamplesEndsAnEndlessCard) {
  DriverCardOptions options;
  options.max_samples = 5;
  const auto card = fixture({}, options);
  RawBatch batch;
  int n = 0;
  while (card->next(batch)) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_EQ(card->total_samples(), 5u);
}

}  // namespace
}  // namespace edgestamp
