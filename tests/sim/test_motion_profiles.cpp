// Motion profiles: analytic derivatives against finite differences, and the shape of the
// point-to-point moves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/sim/motion_profile.hpp"
#include "expect_error.hpp"

namespace edgestamp::sim {
namespace {

// Central differences of position (for velocity) and of velocity (for acceleration). `h_s`
// is small against the profile's time scale, so the truncation error is far below 1e-6 of the
// scales; the scales keep the comparison meaningful where the true value crosses zero.
void expect_consistent_derivatives(const MotionProfile& profile, const std::vector<double>& times,
                                   double h_s, double velocity_scale, double acceleration_scale) {
  for (double t : times) {
    const MotionState s = profile.at(t);
    const double v_fd =
        (profile.at(t + h_s).position_rad - profile.at(t - h_s).position_rad) / (2.0 * h_s);
    const double a_fd =
        (profile.at(t + h_s).velocity_rad_s - profile.at(t - h_s).velocity_rad_s) / (2.0 * h_s);
    EXPECT_NEAR(s.velocity_rad_s, v_fd, 1e-6 * (std::fabs(s.velocity_rad_s) + velocity_scale))
        << "t = " << t;
    EXPECT_NEAR(s.acceleration_rad_s2, a_fd,
                1e-6 * (std::fabs(s.acceleration_rad_s2) + acceleration_scale))
        << "t = " << t;
  }
}

std::vector<double> grid(double from_s, double to_s, int n) {
  std::vector<double> times;
  for (int i = 0; i < n; ++i) times.push_back(from_s + (to_s - from_s) * (i + 0.5) / n);
  return times;
}

using test::expect_error;

TEST(MotionProfiles, SmoothProfilesHaveExactDerivatives) {
  const double w = 2.0 * std::numbers::pi * 37.0;
  expect_consistent_derivatives(SineProfile(0.3, 37.0, 1.0), grid(-0.1, 0.2, 400), 1e-7, 0.3 * w,
                                0.3 * w * w);
  const double wv = 2.0 * std::numbers::pi * 90.0;
  expect_consistent_derivatives(VibrationProfile(0.002, 90.0, 4.0), grid(0.0, 0.1, 400), 1e-7,
                                0.002 * wv, 0.002 * wv * wv);
  expect_consistent_derivatives(ConstantVelocityProfile(-3.5, 2.0), grid(-1.0, 5.0, 50), 1e-5, 3.5,
                                1.0);
  expect_consistent_derivatives(ConstantAccelerationProfile(-2.0, 3.0, 1.0), grid(-1.0, 5.0, 50),
                                1e-5, 10.0, 2.0);
  expect_consistent_derivatives(PolynomialProfile({1.0, -2.0, 0.5, 0.25}), grid(-2.0, 2.0, 50),
                                1e-5, 5.0, 5.0);
}

TEST(MotionProfiles, ConstantProfilesAreWhatTheyNameThemselves) {
  const MotionState v = ConstantVelocityProfile(2.5, -1.0).at(4.0);
  EXPECT_DOUBLE_EQ(v.position_rad, 9.0);
  EXPECT_EQ(v.velocity_rad_s, 2.5);
  EXPECT_EQ(v.acceleration_rad_s2, 0.0);
  const MotionState a = ConstantAccelerationProfile(3.0, -1.0, 0.5).at(2.0);
  EXPECT_DOUBLE_EQ(a.position_rad, 0.5 - 2.0 + 6.0);
  EXPECT_DOUBLE_EQ(a.velocity_rad_s, 5.0);
  EXPECT_EQ(a.acceleration_rad_s2, 3.0);
}

TEST(MotionProfiles, ChirpSweepsWithExactDerivativesAndContinuousPhase) {
  const double amplitude = 0.01;
  const double f0 = 5.0;
  const double f1 = 100.0;
  const double sweep = 0.5;
  const ChirpProfile chirp(amplitude, f0, f1, sweep, 2.0);
  const double w1 = 2.0 * std::numbers::pi * f1;
  std::vector<double> times = grid(-0.05, 0.8, 2000);
  times.erase(
      std::remove_if(times.begin(), times.end(),
                     [&](double t) { return std::fabs(t) < 1e-6 || std::fabs(t - sweep) < 1e-6; }),
      times.end());
  expect_consistent_derivatives(chirp, times, 1e-7, amplitude * w1, amplitude * w1 * w1);

  // The formula inside the sweep, and f1 held afterwards with continuous phase and velocity.
  const double t = 0.3;
  EXPECT_NEAR(chirp.at(t).position_rad,
              2.0 + amplitude * std::sin(2.0 * std::numbers::pi *
                                         (f0 * t + (f1 - f0) * t * t / (2.0 * sweep))),
              1e-14);
  // Over 2e-12 s the true change is below 2e-11 rad and 1e-8 rad/s; a phase jump is ~amplitude.
  const double d = 1e-12;
  EXPECT_NEAR(chirp.at(sweep - d).position_rad, chirp.at(sweep + d).position_rad, 1e-10);
  EXPECT_NEAR(chirp.at(sweep - d).velocity_rad_s, chirp.at(sweep + d).velocity_rad_s, 1e-6);
  const double after = sweep + 0.1;
  EXPECT_NEAR(chirp.at(after + 1.0 / f1).position_rad, chirp.at(after).position_rad, 1e-12);
  EXPECT_DOUBLE_EQ(chirp.shortest_period_s(), 1.0 / f1);
  expect_error([] { ChirpProfile(0.1, 1.0, 2.0, 0.0, 0.0); }, {"sweep_s", "0"});
  expect_error([] { ChirpProfile(0.1, -1.0, 2.0, 1.0, 0.0); }, {"f0_hz", "-1"});
  expect_error([] { ChirpProfile(0.1, 1.0, std::nan(""), 1.0, 0.0); }, {"f1_hz", "nan"});
}

// Switching instants of one cycle, for keeping finite-difference windows off them.
std::vector<double> switching_instants(const TrapezoidalMoveProfile& p) {
  const double ta = p.accel_s();
  const double tc = p.cruise_s();
  const double m = p.move_s();
  const double back = m + p.dwell_s();
  return {0.0, ta, ta + tc, m, back, back + ta, back + ta + tc, back + m, p.cycle_s()};
}

double distance_to_switch(const TrapezoidalMoveProfile& p, double t) {
  const double tau = t - std::floor(t / p.cycle_s()) * p.cycle_s();
  double nearest = std::numeric_limits<double>::infinity();
  for (double s : switching_instants(p)) nearest = std::fmin(nearest, std::fabs(tau - s));
  return nearest;
}

void check_trapezoid(const TrapezoidalMoveProfile& p, double distance, double v_max, double a_max,
                     double offset) {
  const double h = 1e-5 * p.move_s();
  std::vector<double> times;
  for (double t : grid(-p.cycle_s(), 3.0 * p.cycle_s(), 3000)) {
    if (distance_to_switch(p, t) > 2.0 * h) times.push_back(t);
  }
  // Right next to every switching instant, on both sides.
  for (int cycle = 0; cycle < 3; ++cycle) {
    for (double s : switching_instants(p)) {
      for (double side : {-3.0, 3.0}) times.push_back(cycle * p.cycle_s() + s + side * h);
    }
  }
  expect_consistent_derivatives(p, times, h, v_max, a_max);

  double peak_v = 0.0;
  for (double t : grid(0.0, 2.0 * p.cycle_s(), 20000)) {
    const MotionState s = p.at(t);
    EXPECT_GE(s.position_rad, offset - 1e-12);
    EXPECT_LE(s.position_rad, offset + distance + 1e-12);
    EXPECT_LE(std::fabs(s.velocity_rad_s), v_max * (1.0 + 1e-12));
    EXPECT_LE(std::fabs(s.acceleration_rad_s2), a_max);
    peak_v = std::fmax(peak_v, std::fabs(s.velocity_rad_s));
  }
  EXPECT_NEAR(peak_v, p.peak_velocity_rad_s(), 1e-3 * p.peak_velocity_rad_s());
  for (int cycle = 0; cycle < 5; ++cycle) {
    const double start = cycle * p.cycle_s();
    EXPECT_EQ(p.at(start + p.move_s() + 0.5 * p.dwell_s()).position_rad, offset + distance);
    EXPECT_EQ(p.at(start + p.cycle_s() - 0.5 * p.dwell_s()).position_rad, offset);
    EXPECT_NEAR(p.at(start).position_rad, offset, 1e-12);
  }
}

TEST(MotionProfiles, TrapezoidalMoveReachesVmaxAndReturns) {
  const TrapezoidalMoveProfile p(2.0, 4.0, 20.0, 0.1, 0.5);
  EXPECT_DOUBLE_EQ(p.peak_velocity_rad_s(), 4.0);
  EXPECT_DOUBLE_EQ(p.accel_s(), 0.2);
  EXPECT_DOUBLE_EQ(p.cruise_s(), 0.3);
  EXPECT_DOUBLE_EQ(p.cycle_s(), 2.0 * (0.7 + 0.1));
  check_trapezoid(p, 2.0, 4.0, 20.0, 0.5);
}

TEST(MotionProfiles, TriangularMoveStaysBelowVmax) {
  const TrapezoidalMoveProfile p(0.5, 10.0, 20.0, 0.05, -1.0);
  EXPECT_EQ(p.cruise_s(), 0.0);
  EXPECT_DOUBLE_EQ(p.peak_velocity_rad_s(), std::sqrt(0.5 * 20.0));
  EXPECT_LT(p.peak_velocity_rad_s(), 10.0);
  check_trapezoid(p, 0.5, 10.0, 20.0, -1.0);
}

TEST(MotionProfiles, TrapezoidWithoutDwellReversesContinuously) {
  const TrapezoidalMoveProfile p(1.0, 2.0, 8.0, 0.0, 0.0);
  EXPECT_EQ(p.at(p.move_s()).position_rad, 1.0);
  EXPECT_EQ(p.at(p.move_s()).velocity_rad_s, 0.0);
  EXPECT_NEAR(p.at(p.cycle_s() * 7.0 + 1e-12).position_rad, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.shortest_period_s(), p.cycle_s());
}

TEST(MotionProfiles, TrapezoidRejectsBadInputsNamingTheKey) {
  expect_error([] { TrapezoidalMoveProfile(0.0, 1.0, 1.0, 0.1, 0.0); }, {"distance_rad", "0"});
  expect_error([] { TrapezoidalMoveProfile(1.0, -2.0, 1.0, 0.1, 0.0); }, {"v_max_rad_s", "-2"});
  expect_error([] { TrapezoidalMoveProfile(1.0, 1.0, std::nan(""), 0.1, 0.0); },
               {"a_max_rad_s2", "nan"});
  expect_error([] { TrapezoidalMoveProfile(1.0, 1.0, 1.0, -0.1, 0.0); }, {"dwell_s", "-0.1"});
  expect_error(
      [] { TrapezoidalMoveProfile(std::numeric_limits<double>::infinity(), 1.0, 1.0, 0.1, 0.0); },
      {"distance_rad", "inf"});
}

TEST(MotionProfiles, ShortestPeriodBoundsTheSimulatorStep) {
  EXPECT_DOUBLE_EQ(SineProfile(1.0, 50.0, 0.0).shortest_period_s(), 0.02);
  EXPECT_DOUBLE_EQ(SineProfile(1.0, -50.0, 0.0).shortest_period_s(), 0.02);
  EXPECT_DOUBLE_EQ(VibrationProfile(1e-3, 400.0, 0.0).shortest_period_s(), 1.0 / 400.0);
  EXPECT_TRUE(std::isinf(SineProfile(1.0, 0.0, 0.0).shortest_period_s()));
  EXPECT_TRUE(std::isinf(ConstantVelocityProfile(1.0, 0.0).shortest_period_s()));
  EXPECT_TRUE(std::isinf(ConstantAccelerationProfile(1.0, -1.0, 0.0).shortest_period_s()));
  EXPECT_TRUE(std::isinf(PolynomialProfile({0.0, 1.0}).shortest_period_s()));
}

}  // namespace
}  // namespace edgestamp::sim
