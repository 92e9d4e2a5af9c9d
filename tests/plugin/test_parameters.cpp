// Parameter checks: each invalid value is refused with a message naming the key and range.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "parameters.hpp"
#include "strategy_registry.hpp"

namespace edgestamp {
namespace {

const Axis kAxis{20e6, 1e-3};

std::string creation_error(const std::string& strategy, const std::vector<edgestamp_param>& params,
                           const Axis& axis = kAxis) {
  try {
    auto estimator = create_strategy(strategy, axis, params.data(), params.size());
    return estimator ? "" : "unknown strategy";
  } catch (const ParameterError& e) {
    return e.what();
  }
}

TEST(Parameters, DefaultsAreTheSettingsOfThePaper) {
  EXPECT_EQ(creation_error("time_stamping", {}), "");
  EXPECT_EQ(creation_error("time_stamping", {{"events", "5"}, {"order", "2"}, {"skip", "3"}}), "");
  EXPECT_EQ(creation_error("naive_difference", {}), "");
}

TEST(Parameters, EventsMustExceedOrder) {
  const std::string message = creation_error("time_stamping", {{"events", "2"}, {"order", "2"}});
  EXPECT_NE(message.find("'events'"), std::string::npos) << message;
  EXPECT_NE(message.find("[3, 64]"), std::string::npos) << message;
}

TEST(Parameters, RangesOfOrderEventsAndSkip) {
  EXPECT_NE(creation_error("time_stamping", {{"order", "0"}}).find("[1, 4]"), std::string::npos);
  EXPECT_NE(creation_error("time_stamping", {{"order", "5"}}).find("'order'"), std::string::npos);
  EXPECT_NE(creation_error("time_stamping", {{"events", "65"}}).find("64"), std::string::npos);
  EXPECT_NE(creation_error("time_stamping", {{"skip", "-1"}}).find("'skip'"), std::string::npos);
  EXPECT_EQ(creation_error("time_stamping", {{"events", "64"}, {"order", "4"}}), "");
}

TEST(Parameters, NonIntegersAreRefusedWithTheValue) {
  const std::string message = creation_error("time_stamping", {{"events", "5.5"}});
  EXPECT_NE(message.find("'5.5' is not an integer"), std::string::npos) << message;
  EXPECT_NE(creation_error("time_stamping", {{"skip", "auto3"}}).find("'auto3'"),
            std::string::npos);
  EXPECT_NE(creation_error("time_stamping", {{"skip", ""}}).find("not an integer"),
            std::string::npos);
}

TEST(Parameters, UnknownKeysListTheKnownOnes) {
  const std::string message = creation_error("time_stamping", {{"evnets", "5"}});
  EXPECT_NE(message.find("unknown key 'evnets'"), std::string::npos) << message;
  EXPECT_NE(message.find("events"), std::string::npos) << message;
  EXPECT_NE(creation_error("naive_difference", {{"skip", "1"}}).find("unknown key 'skip'"),
            std::string::npos);
}

TEST(Parameters, DuplicateKeysAreRefused) {
  EXPECT_NE(creation_error("time_stamping", {{"skip", "1"}, {"skip", "2"}}).find("twice"),
            std::string::npos);
}

TEST(Parameters, UnknownStrategyGivesNoEstimator) {
  EXPECT_EQ(creation_error("kalman", {}), "unknown strategy");
}

TEST(Parameters, AxisMustHaveAClockAndAResolution) {
  EXPECT_NE(creation_error("time_stamping", {}, Axis{0.0, 1e-3}).find("clock_hz"),
            std::string::npos);
  EXPECT_NE(creation_error("naive_difference", {}, Axis{1e6, 0.0}).find("rad_per_count"),
            std::string::npos);
}

TEST(Parameters, RealsBooleansTextAndKeywordsAreReadAndCheckedWithTheirKey) {
  const std::vector<edgestamp_param> given{
      {"bandwidth_hz", "1e2"}, {"calibrate", "true"}, {"file", "table.csv"}, {"skip", "auto"}};
  Parameters p(given.data(), given.size());
  EXPECT_FALSE(p.is("calibrate", "auto"));
  EXPECT_TRUE(p.is("skip", "auto"));
  EXPECT_DOUBLE_EQ(p.real("bandwidth_hz", 50.0, 0.1, 1e4), 100.0);
  EXPECT_DOUBLE_EQ(p.real("absent", 50.0, 0.1, 1e4), 50.0);
  EXPECT_TRUE(p.boolean("calibrate", false));
  EXPECT_EQ(p.text("file", ""), "table.csv");
  EXPECT_NO_THROW(p.reject_unknown());

  const auto error = [](const char* key, const char* value, auto read) {
    const std::vector<edgestamp_param> one{{key, value}};
    Parameters q(one.data(), one.size());
    try {
      read(q);
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto real = [](Parameters& q) { q.real("bandwidth_hz", 1.0, 0.1, 1e4); };
  EXPECT_EQ(error("bandwidth_hz", "fast", real),
            "key 'bandwidth_hz' = 'fast' is not a number; allowed: [0.1, 10000]");
  EXPECT_EQ(error("bandwidth_hz", "nan", real),
            "key 'bandwidth_hz' = nan is out of range; allowed: [0.1, 10000]");
  EXPECT_EQ(error("bandwidth_hz", "1e5", real),
            "key 'bandwidth_hz' = 1e5 is out of range; allowed: [0.1, 10000]");
  EXPECT_EQ(error("bandwidth_hz", "", real),
            "key 'bandwidth_hz' = '' is not a number; allowed: [0.1, 10000]");
  EXPECT_EQ(error("calibrate", "yes", [](Parameters& q) { q.boolean("calibrate", false); }),
            "key 'calibrate' = 'yes' is not a boolean; allowed: true, false");
}

}  // namespace
}  // namespace edgestamp
