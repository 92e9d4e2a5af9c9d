// Asserts that an estimate holds no NaN or infinity in any field a controller reads, for the
// plugin's Estimate (fields) and the wire's msg::Estimate (accessors) alike: a bad-input test
// must check every field, not only the one it is about.
#pragma once

#include <gtest/gtest.h>

#include <cmath>

namespace edgestamp::test {

inline ::testing::AssertionResult finite_values(double position, double velocity,
                                                double acceleration) {
  if (std::isfinite(position) && std::isfinite(velocity) && std::isfinite(acceleration)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "not finite: position " << position << ", velocity "
                                       << velocity << ", acceleration " << acceleration;
}

// Use as EXPECT_TRUE(test::all_finite(e)) << "where".
template <typename E>
::testing::AssertionResult all_finite(const E& e) {
  if constexpr (requires { e.sample_time_s(); }) {
    // The wire estimate also carries the sample time a controller schedules by.
    if (!std::isfinite(e.sample_time_s())) {
      return ::testing::AssertionFailure() << "sample_time_s " << e.sample_time_s();
    }
    return finite_values(e.position(), e.velocity(), e.acceleration());
  } else {
    return finite_values(e.position, e.velocity, e.acceleration);
  }
}

}  // namespace edgestamp::test
