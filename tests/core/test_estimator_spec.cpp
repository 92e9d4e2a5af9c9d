#include <gtest/gtest.h>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/estimator_spec.hpp"

namespace edgestamp {
namespace {

TEST(EstimatorSpec, NameStrategyAndParameters) {
  const EstimatorSpec spec = parse_estimator_spec("ts3=time_stamping:events=5,order=2,skip=3");
  EXPECT_EQ(spec.name, "ts3");
  EXPECT_EQ(spec.strategy, "time_stamping");
  ASSERT_EQ(spec.parameters.size(), 3u);
  EXPECT_EQ(spec.parameters[2].key, "skip");
  EXPECT_EQ(spec.parameters[2].value, "3");
}

TEST(EstimatorSpec, ParametersAreOptional) {
  const EstimatorSpec spec = parse_estimator_spec("naive=naive_difference");
  EXPECT_EQ(spec.strategy, "naive_difference");
  EXPECT_TRUE(spec.parameters.empty());
}

TEST(EstimatorSpec, BadSyntaxQuotesTheText) {
  for (const char* text : {"time_stamping", "=time_stamping", "a=", "a=ts:events", "a=ts:=3",
                           "a:b=c", "a=ts:events=5,"}) {
    try {
      parse_estimator_spec(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + text + "'"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace edgestamp
