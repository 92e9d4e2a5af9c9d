// Parameter checks: each invalid value is refused with a message naming the key and range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "edge_time.hpp"
#include "parameters.hpp"
#include "pll_tracker.hpp"
#include "strategy_registry.hpp"
#include "time_stamping.hpp"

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

// A listing line's columns: separated by two spaces or more, single spaces inside.
std::vector<std::string> columns_of(std::string_view line) {
  std::vector<std::string> columns;
  while (!line.empty()) {
    const std::size_t gap = line.find("  ");
    columns.emplace_back(line.substr(0, gap));
    const std::size_t next = line.find_first_not_of(' ', gap);
    if (next == std::string_view::npos) break;
    line.remove_prefix(next);
  }
  return columns;
}

const ParameterSpec& spec_of(std::string_view strategy, std::string_view key) {
  for (const ParameterSpec& spec : strategy_parameters(strategy)) {
    if (spec.key == key) return spec;
  }
  throw std::logic_error("no key " + std::string(key));
}

TEST(Parameters, TheListingShowsEveryKeyOfTheTableAndCreateAcceptsItsListedDefault) {
  // Keys that others need: skip auto for the auto keys, calibrate for the calibration ones,
  // on an axis of 400 counts per revolution. A key given replaces its context entry.
  const Axis rotary{20e6, 2.0 * std::numbers::pi / 400.0};
  const std::vector<edgestamp_param> time_stamping_context{{"skip", "auto"}, {"calibrate", "true"}};
  int accepted = 0;
  for (const edgestamp_strategy_info& info : strategy_infos()) {
    const auto table = strategy_parameters(info.name);
    std::vector<std::string_view> lines;
    for (std::string_view text = info.parameters; !text.empty();) {
      const std::size_t end = text.find('\n');
      ASSERT_NE(end, std::string_view::npos) << "every line ends with a newline: " << info.name;
      lines.push_back(text.substr(0, end));
      text.remove_prefix(end + 1);
    }
    ASSERT_EQ(lines.size(), table.size()) << info.name;
    for (std::size_t i = 0; i < table.size(); ++i) {
      const ParameterSpec& spec = table[i];
      const std::vector<std::string> columns = columns_of(lines[i]);
      ASSERT_EQ(columns.size(), 4u) << lines[i];
      EXPECT_EQ(columns[0], spec.key);
      EXPECT_EQ(columns[3], spec.meaning);
      if (!spec.shown_default.empty()) {
        EXPECT_NE(columns[1], "") << lines[i];  // a description, not a value to give
        continue;
      }
      std::vector<edgestamp_param> params;
      if (std::string_view(info.name) == "time_stamping") {
        for (const edgestamp_param& p : time_stamping_context) {
          if (p.key != spec.key) params.push_back(p);
        }
      }
      params.push_back({columns[0].c_str(), columns[1].c_str()});
      EXPECT_EQ(creation_error(info.name, params, rotary), "") << lines[i];
      ++accepted;
    }
  }
  // All but counts_per_rev (time_stamping, edge_kalman and its alias recommended), whose
  // default is derived.
  EXPECT_EQ(accepted, 14 + 13 + 13);
}

TEST(Parameters, EveryTableEntryRefusesAValueOutsideItsBoundsNamingTheKey) {
  const auto real_text = [](double x) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", x);
    return std::string(text);
  };
  const double infinity = std::numeric_limits<double>::infinity();
  int refused = 0;
  for (const edgestamp_strategy_info& info : strategy_infos()) {
    for (const ParameterSpec& spec : strategy_parameters(info.name)) {
      std::vector<std::string> values;
      switch (spec.kind) {
        case ParameterKind::kInteger:
        case ParameterKind::kIntegerOrKeyword:
          values = {std::to_string(static_cast<std::int64_t>(spec.min) - 1),
                    std::to_string(static_cast<std::int64_t>(spec.max) + 1)};
          break;
        case ParameterKind::kReal:
          values = {real_text(std::nextafter(spec.min, -infinity)),
                    real_text(std::nextafter(spec.max, infinity))};
          break;
        case ParameterKind::kBoolean:
          values = {"maybe"};
          break;
      }
      const std::string key(spec.key);
      for (const std::string& value : values) {
        const std::string message = creation_error(info.name, {{key.c_str(), value.c_str()}});
        EXPECT_NE(message.find("key '" + key + "' = "), std::string::npos) << message;
        EXPECT_NE(message.find(value), std::string::npos) << message;
        EXPECT_NE(message.find("allowed: "), std::string::npos) << message;
        ++refused;
      }
    }
  }
  // Below and above for each number, a non-boolean: time_stamping, pll and edge_time 14
  // numbers and 1 boolean, edge_kalman and its alias recommended 12 and 2 each.
  EXPECT_EQ(refused, 2 * 14 + 1 + 2 * (2 * 12 + 2));
}

TEST(Parameters, TableDefaultsAreTheEstimatorsOwn) {
  const TimeStampingConfig time_stamping;
  EXPECT_EQ(spec_of("time_stamping", "events").fallback, time_stamping.events);
  EXPECT_EQ(spec_of("time_stamping", "order").fallback, time_stamping.order);
  EXPECT_EQ(spec_of("time_stamping", "skip").fallback, time_stamping.skip);
  EXPECT_EQ(spec_of("time_stamping", "calibrate").fallback, time_stamping.calibrate ? 1.0 : 0.0);
  const AutoSkipConfig& auto_skip = time_stamping.auto_skip_config;
  EXPECT_EQ(spec_of("time_stamping", "edge_error_counts").fallback, auto_skip.edge_error_counts);
  EXPECT_EQ(spec_of("time_stamping", "max_window_s").fallback, auto_skip.max_window_s);
  EXPECT_EQ(spec_of("time_stamping", "max_skip").fallback, auto_skip.max_skip);
  const EdgeCalibrationConfig& calibration = time_stamping.calibration;
  EXPECT_EQ(spec_of("time_stamping", "calibration_events").fallback, calibration.window_events);
  EXPECT_EQ(spec_of("time_stamping", "calibration_memory").fallback, calibration.memory);
  EXPECT_EQ(spec_of("time_stamping", "calibration_learns_per_update").fallback,
            calibration.learns_per_update);
  EXPECT_EQ(spec_of("time_stamping", "calibration_events").max, EdgeCalibration::kMaxWindowEvents);
  EXPECT_EQ(spec_of("time_stamping", "calibration_memory").min, EdgeCalibration::kMinUpdates);
  char calibrated[64];
  std::snprintf(calibrated, sizeof calibrated, "(%g with calibrate)",
                AutoSkipConfig::kCalibratedEdgeErrorCounts);
  EXPECT_NE(spec_of("time_stamping", "edge_error_counts").meaning.find(calibrated),
            std::string_view::npos);

  const PllTrackerConfig pll;
  EXPECT_EQ(spec_of("pll", "bandwidth_hz").fallback, pll.bandwidth_hz);
  EXPECT_EQ(spec_of("pll", "order").fallback, pll.order);
  EXPECT_EQ(spec_of("pll", "rate_hz").fallback, pll.rate_hz);
  EXPECT_EQ(spec_of("edge_time", "timeout_s").fallback, EdgeTimeConfig{}.timeout_s);
  EXPECT_TRUE(strategy_parameters("naive_difference").empty());
  EXPECT_TRUE(strategy_parameters("kalman").empty());
}

TEST(Parameters, AMisspeltKeyIsReportedBeforeTheRuleItsAbsenceBreaks) {
  const std::string message = creation_error("time_stamping", {{"skp", "auto"}, {"max_skip", "7"}});
  EXPECT_NE(message.find("unknown key 'skp'"), std::string::npos) << message;
  EXPECT_NE(message.find("known keys: events, order, skip, "), std::string::npos) << message;
}

}  // namespace
}  // namespace edgestamp
