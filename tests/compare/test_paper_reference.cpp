// The paper's reference: each building block against its defining property, then the whole
// against analytic motion, with the quantization noise the bounds are derived from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgestamp/compare/paper_reference.hpp"

namespace edgestamp {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRateHz = 1000.0;
constexpr double kCutoffHz = 50.0;
constexpr int kOrder = 5;

std::vector<double> sine(std::size_t samples, double amplitude, double frequency_hz,
                         double phase_rad = 0.0) {
  std::vector<double> x(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    x[i] = amplitude *
           std::sin(2.0 * kPi * frequency_hz * static_cast<double>(i) / kRateHz + phase_rad);
  }
  return x;
}

// Amplitude and phase of the frequency_hz component over [first, last), by projection onto sin
// and cos; exact for a pure sine when the span holds whole periods.
struct Tone {
  double amplitude;
  double phase_rad;
};
Tone fit_tone(const std::vector<double>& x, double frequency_hz, std::size_t first,
              std::size_t last) {
  double s = 0.0;
  double c = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double arg = 2.0 * kPi * frequency_hz * static_cast<double>(i) / kRateHz;
    s += x[i] * std::sin(arg);
    c += x[i] * std::cos(arg);
  }
  const double n = static_cast<double>(last - first);
  return {2.0 * std::hypot(s, c) / n, std::atan2(c, s)};
}

std::vector<std::size_t> local_maxima(const std::vector<double>& x, std::size_t first,
                                      std::size_t last) {
  std::vector<std::size_t> peaks;
  for (std::size_t i = first + 1; i + 1 < last; ++i) {
    if (x[i] > x[i - 1] && x[i] >= x[i + 1]) {
      peaks.push_back(i);
    }
  }
  return peaks;
}

double rms(const std::vector<double>& e) {
  double sum = 0.0;
  for (double v : e) {
    sum += v * v;
  }
  return std::sqrt(sum / static_cast<double>(e.size()));
}

TEST(ButterworthLowpass, UnitGainAtDcAndHalfPowerAtCutoff) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  EXPECT_NEAR(std::abs(frequency_response(sections, 0.0, kRateHz)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(frequency_response(sections, kCutoffHz, kRateHz)), 1.0 / std::sqrt(2.0),
              1e-9);
}

// In the passband the drop, (f / fc)^10 / 2, is below the resolution of a double near 1 until a
// few Hz (1e-17 at 0.2 Hz) while evaluating the cascade rounds by a few ulps (2e-15 measured), so
// there the check is "never rises by more than rounding" and from 5 Hz on it is strict.
TEST(ButterworthLowpass, MagnitudeDecreasesMonotonicallyToNyquist) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  double previous = std::abs(frequency_response(sections, 0.0, kRateHz));
  constexpr int kSteps = 5000;
  for (int k = 1; k < kSteps; ++k) {
    const double f_hz = 0.5 * kRateHz * k / kSteps;
    const double magnitude = std::abs(frequency_response(sections, f_hz, kRateHz));
    if (f_hz >= 5.0) {
      ASSERT_LT(magnitude, previous) << "at " << f_hz << " Hz";
    } else {
      ASSERT_LE(magnitude, previous + 1e-14) << "at " << f_hz << " Hz";
    }
    previous = magnitude;
  }
  EXPECT_LT(std::abs(frequency_response(sections, 0.5 * kRateHz, kRateHz)), 1e-12);
}

// The pre-warped bilinear Butterworth has |H|^2 = 1 / (1 + (tan(pi f / rate) / tan(pi fc /
// rate))^(2 n)) exactly; matching it at every order checks the pole angles, the Q ordering and
// the odd-order first-order section together.
TEST(ButterworthLowpass, MatchesTheAnalyticMagnitudeAtEveryOrder) {
  for (int order = 1; order <= 8; ++order) {
    const auto sections = butterworth_lowpass(order, 120.0, kRateHz);
    ASSERT_EQ(sections.size(), static_cast<std::size_t>((order + 1) / 2));
    if (order % 2 == 1) {
      EXPECT_EQ(sections.front().b2, 0.0);
      EXPECT_EQ(sections.front().a2, 0.0);
    }
    for (double f_hz = 0.0; f_hz < 490.0; f_hz += 7.0) {
      const double ratio = std::tan(kPi * f_hz / kRateHz) / std::tan(kPi * 120.0 / kRateHz);
      const double expected = 1.0 / std::sqrt(1.0 + std::pow(ratio, 2 * order));
      EXPECT_NEAR(std::abs(frequency_response(sections, f_hz, kRateHz)), expected, 1e-12)
          << "order " << order << " at " << f_hz << " Hz";
    }
  }
}

// scipy.signal.butter(5, 50, fs=1000, output='sos') orders its sections the same way; its
// gain sits in the first section, so compare denominators and the overall gain.
TEST(ButterworthLowpass, MatchesScipyForThePapersFilter) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  ASSERT_EQ(sections.size(), 3u);
  const double scipy_a[3][2] = {{-0.72654252800536101, 0.0},
                                {-1.5216904260722459, 0.60000000000000009},
                                {-1.7363101655347295, 0.82566454862066063}};
  double gain = 1.0;
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(sections[k].a1, scipy_a[k][0], 1e-14);
    EXPECT_NEAR(sections[k].a2, scipy_a[k][1], 1e-14);
    gain *= sections[k].b0;
  }
  EXPECT_NEAR(gain, 5.9795780370003236e-05, 1e-18);
}

TEST(Filter, SteadyStateSineHasTheFrequencyResponsesGainAndPhase) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  for (double f_hz : {5.0, 30.0, 50.0, 100.0}) {
    const std::vector<double> y = filter(sections, sine(3000, 1.0, f_hz));
    // From 1 s on, the start-up transient (slowest pole 0.909 per sample) is below 1e-40.
    const Tone tone = fit_tone(y, f_hz, 1000, 3000);
    const std::complex<double> h = frequency_response(sections, f_hz, kRateHz);
    EXPECT_NEAR(tone.amplitude, std::abs(h), 1e-12) << f_hz << " Hz";
    EXPECT_NEAR(std::remainder(tone.phase_rad - std::arg(h), 2.0 * kPi), 0.0, 1e-9) << f_hz;
  }
}

TEST(Filtfilt, FiveHertzSineKeepsItsTimingAndLosesHSquared) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  const std::vector<double> x = sine(4000, 1.0, 5.0);
  const std::vector<double> zero_phase = filtfilt(sections, x);
  const std::vector<double> causal = filter(sections, x);
  const std::size_t first = 1000;
  const std::size_t last = 3000;

  const Tone tone = fit_tone(zero_phase, 5.0, first, last);
  EXPECT_NEAR(tone.amplitude, std::norm(frequency_response(sections, 5.0, kRateHz)), 1e-12);
  EXPECT_NEAR(tone.phase_rad, 0.0, 1e-9);

  const auto input_peaks = local_maxima(x, first, last);
  const auto zero_phase_peaks = local_maxima(zero_phase, first, last);
  const auto causal_peaks = local_maxima(causal, first, last);
  ASSERT_EQ(input_peaks.size(), 10u);
  ASSERT_EQ(zero_phase_peaks.size(), input_peaks.size());
  ASSERT_EQ(causal_peaks.size(), input_peaks.size());
  for (std::size_t k = 0; k < input_peaks.size(); ++k) {
    EXPECT_LE(std::max(zero_phase_peaks[k], input_peaks[k]) -
                  std::min(zero_phase_peaks[k], input_peaks[k]),
              1u);
    // The causal filter's group delay at 5 Hz is about 5 ms, so the peak test can see a shift.
    EXPECT_GE(causal_peaks[k], input_peaks[k] + 4);
  }

  // Cross-correlation peaks at lag 0 among lags within a quarter period.
  int best_lag = 1000;
  double best = -1e300;
  for (int lag = -50; lag <= 50; ++lag) {
    double sum = 0.0;
    for (std::size_t i = first; i < last; ++i) {
      sum += x[i] * zero_phase[static_cast<std::size_t>(static_cast<long>(i) + lag)];
    }
    if (sum > best) {
      best = sum;
      best_lag = lag;
    }
  }
  EXPECT_EQ(best_lag, 0);
}

// At the cutoff the causal filter lags by 5/8 of a period; the zero-phase one must not lag at all
// and must halve the amplitude (|H|^2 = 1/2).
TEST(Filtfilt, SineAtTheCutoffIsHalvedWithoutPhaseShift) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  const std::vector<double> y = filtfilt(sections, sine(3000, 1.0, kCutoffHz, 0.4));
  const Tone tone = fit_tone(y, kCutoffHz, 1000, 2000);
  EXPECT_NEAR(tone.amplitude, 0.5, 1e-9);
  EXPECT_NEAR(tone.phase_rad, 0.4, 1e-9);
}

// Values from scipy.signal.sosfiltfilt(butter(5, 50, fs=1000, output='sos'), x, padlen=...) for
// x[i] = sin(0.037 i) + 0.3 cos(0.9 i) + 0.001 ((i * i) % 17), i < 500: the padding, the steady
// initial states and both passes as scipy does them, at scipy's 21 and at our default.
TEST(Filtfilt, MatchesScipySosfiltfilt) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  ASSERT_EQ(filtfilt_padding(sections), 217u);
  std::vector<double> x(500);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double di = static_cast<double>(i);
    x[i] =
        std::sin(0.037 * di) + 0.3 * std::cos(0.9 * di) + 0.001 * static_cast<double>(i * i % 17);
  }
  const std::size_t at[] = {0, 1, 50, 250, 498, 499};
  const double scipy_21[] = {0.29217066203591868, 0.26831500149760451,  0.96780216880277892,
                             0.18209287545665775, -0.63694546425554799, -0.66170647524967141};
  const double scipy_217[] = {0.30000000003415239, 0.27551540457824963,  0.96776003666033916,
                              0.18209287545614442, -0.64123025088745034, -0.67173217408736052};
  const double scipy_causal[] = {1.7938734111000969e-05, 0.00017459396095577319,
                                 1.0042258180408448,     0.53174609744037626,
                                 -0.70916322644787944,   -0.68415646039409284};
  const std::vector<double> y21 = filtfilt(sections, x, 21);
  const std::vector<double> y217 = filtfilt(sections, x);
  const std::vector<double> causal = filter(sections, x);
  for (std::size_t k = 0; k < std::size(at); ++k) {
    EXPECT_NEAR(y21[at[k]], scipy_21[k], 1e-13) << "sample " << at[k];
    EXPECT_NEAR(y217[at[k]], scipy_217[k], 1e-13) << "sample " << at[k];
    EXPECT_NEAR(causal[at[k]], scipy_causal[k], 1e-13) << "sample " << at[k];
  }
}

TEST(Differentiate, ExactForQuadraticsIncludingTheEnds) {
  std::vector<double> x(20);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    x[i] = 3.0 + 2.0 * t_s - 5000.0 * t_s * t_s;
  }
  const std::vector<double> v = differentiate(x, kRateHz);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    EXPECT_NEAR(v[i], 2.0 - 10000.0 * t_s, 1e-9) << "sample " << i;
  }
}

TEST(SecondDerivative, ExactForCubicsIncludingTheEnds) {
  std::vector<double> x(20);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    x[i] = 1.0 - t_s + 40.0 * t_s * t_s + 2e5 * t_s * t_s * t_s;
  }
  const std::vector<double> a = second_derivative(x, kRateHz);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    EXPECT_NEAR(a[i], 80.0 + 1.2e6 * t_s, 1e-5) << "sample " << i;
  }
}

TEST(QuantizePosition, CountIsTheLowerEdgePlusHalf) {
  const double q_rad = 2.0 * kPi / 20000.0;
  EXPECT_NEAR(quantize_position_rad(0.0, 20000.0), 0.5 * q_rad, 1e-18);
  EXPECT_NEAR(quantize_position_rad(3.2 * q_rad, 20000.0), 3.5 * q_rad, 1e-15);
  EXPECT_NEAR(quantize_position_rad(-1e-9, 20000.0), -0.5 * q_rad, 1e-18);
  EXPECT_NEAR(quantize_position_rad(-2.7 * q_rad, 20000.0), -2.5 * q_rad, 1e-15);
}

struct Errors {
  double rms_position_rad, rms_velocity_rad_s, rms_acceleration_rad_s2, mean_position_rad;
};

// Errors against A sin(2 pi f t) over [first, last).
Errors sine_errors(const ReferenceSignals& r, double amplitude_rad, double frequency_hz,
                   std::size_t first, std::size_t last) {
  const double w = 2.0 * kPi * frequency_hz;
  std::vector<double> ep, ev, ea;
  double sum = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    ep.push_back(r.position_rad[i] - amplitude_rad * std::sin(w * t_s));
    ev.push_back(r.velocity_rad_s[i] - amplitude_rad * w * std::cos(w * t_s));
    ea.push_back(r.acceleration_rad_s2[i] + amplitude_rad * w * w * std::sin(w * t_s));
    sum += ep.back();
  }
  return {rms(ep), rms(ev), rms(ea), sum / static_cast<double>(ep.size())};
}

// The paper's case: A = pi/2 rad, 1 Hz, 1 kHz, 20000 counts/rev, 10 s, 1 s dropped at each end.
// What remains is the quantization noise (q^2/12 white up to Nyquist, q = 3.1e-4 rad) passed by
// |H|^2 and the differences; integrating that spectrum predicts RMS 2.74e-5 rad, 4.66e-3 rad/s
// and 1.11 rad/s^2. Measured: 2.97e-5 rad, 5.05e-3 rad/s, 1.16 rad/s^2 (other amplitudes and
// phases: 2.2-3.0e-5, 3.5-5.6e-3, 0.82-1.32). Bounds at about 1.3x the measurement.
TEST(PaperReference, PapersSineIsAccurateToTheQuantizationNoise) {
  const ReferenceSignals r = paper_reference(sine(10000, kPi / 2.0, 1.0), kRateHz);
  ASSERT_EQ(r.position_rad.size(), 10000u);
  ASSERT_EQ(r.velocity_rad_s.size(), 10000u);
  ASSERT_EQ(r.acceleration_rad_s2.size(), 10000u);
  const Errors e = sine_errors(r, kPi / 2.0, 1.0, 1000, 9000);
  EXPECT_LT(e.rms_position_rad, 4e-5);
  EXPECT_LT(e.rms_velocity_rad_s, 6.5e-3);
  EXPECT_LT(e.rms_acceleration_rad_s2, 1.5);
  // The floor count alone would bias the position by -q/2 = -1.57e-4 rad; with the half count
  // added the mean error is 2.4e-7 rad (measured).
  EXPECT_LT(std::abs(e.mean_position_rad), 5e-6);
}

// With the quantization made negligible only the central differences' truncation remains:
// h^2/6 x''' and h^2/12 x'''' at h = 1 ms, whose RMS over whole periods is A w^3 h^2 / (6 sqrt 2)
// = 4.592e-5 rad/s and A w^4 h^2 / (12 sqrt 2) = 1.443e-4 rad/s^2. This pins down the stencils;
// the filter's passband loss at 1 Hz, (1/50)^10, does not show.
TEST(PaperReference, WithoutQuantizationOnlyTheDifferencesTruncationRemains) {
  const double amplitude_rad = kPi / 2.0;
  const double w = 2.0 * kPi;
  const double h = 1.0 / kRateHz;
  const ReferenceSignals r =
      paper_reference(sine(10000, amplitude_rad, 1.0), kRateHz,
                      {.counts_per_rev = 1e12, .cutoff_hz = 50.0, .order = 5});
  const Errors e = sine_errors(r, amplitude_rad, 1.0, 1000, 9000);
  const double velocity_truncation =
      amplitude_rad * std::pow(w, 3) * h * h / (6.0 * std::sqrt(2.0));
  const double acceleration_truncation =
      amplitude_rad * std::pow(w, 4) * h * h / (12.0 * std::sqrt(2.0));
  EXPECT_LT(e.rms_position_rad, 1e-11);  // measured 5.0e-13
  EXPECT_NEAR(e.rms_velocity_rad_s, velocity_truncation, 0.01 * velocity_truncation);
  EXPECT_NEAR(e.rms_acceleration_rad_s2, acceleration_truncation, 0.01 * acceleration_truncation);
}

// A sine sampled from one zero crossing to another is odd about both ends, so the odd extension
// continues it exactly and the long padding leaves no start-up transient: the ends are as good as
// the middle. (scipy's 21-sample padding leaves 56 rad/s^2 of ringing here.) Measured over all
// 10001 samples: 9.8e-12 rad, 1.30e-4 rad/s, 2.04e-4 rad/s^2.
TEST(PaperReference, EndsAreCleanWhenTheMotionIsOddAboutThem) {
  const double amplitude_rad = kPi / 2.0;
  const ReferenceSignals r =
      paper_reference(sine(10001, amplitude_rad, 1.0), kRateHz,
                      {.counts_per_rev = 1e12, .cutoff_hz = 50.0, .order = 5});
  const double w = 2.0 * kPi;
  double max_position = 0.0, max_velocity = 0.0, max_acceleration = 0.0;
  for (std::size_t i = 0; i < r.position_rad.size(); ++i) {
    const double t_s = static_cast<double>(i) / kRateHz;
    max_position =
        std::max(max_position, std::abs(r.position_rad[i] - amplitude_rad * std::sin(w * t_s)));
    max_velocity = std::max(max_velocity,
                            std::abs(r.velocity_rad_s[i] - amplitude_rad * w * std::cos(w * t_s)));
    max_acceleration =
        std::max(max_acceleration,
                 std::abs(r.acceleration_rad_s2[i] + amplitude_rad * w * w * std::sin(w * t_s)));
  }
  EXPECT_LT(max_position, 1e-10);
  EXPECT_LT(max_velocity, 2e-4);
  EXPECT_LT(max_acceleration, 4e-4);
}

TEST(PaperReference, StandstillIsExactlyConstant) {
  // One position near zero, one many revolutions in, where rounding would scale with the offset
  // if the filter saw absolute positions.
  for (double position_rad : {0.3, -1234.5678}) {
    const ReferenceSignals r = paper_reference(std::vector<double>(2000, position_rad), kRateHz);
    const double quantized_rad = quantize_position_rad(position_rad, 20000.0);
    ASSERT_LE(std::abs(quantized_rad - position_rad), 0.5 * 2.0 * kPi / 20000.0);
    for (std::size_t i = 0; i < r.position_rad.size(); ++i) {
      ASSERT_NEAR(r.position_rad[i], quantized_rad, 1e-12) << "sample " << i;
      ASSERT_NEAR(r.velocity_rad_s[i], 0.0, 1e-12) << "sample " << i;
      ASSERT_NEAR(r.acceleration_rad_s2[i], 0.0, 1e-12) << "sample " << i;
    }
  }
}

template <typename F>
void expect_invalid_argument(F&& call, const std::string& what) {
  try {
    call();
    ADD_FAILURE() << what << ": no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_FALSE(message.empty()) << what;
    EXPECT_EQ(message.find('\n'), std::string::npos) << what << ": " << message;
  }
}

TEST(PaperReference, RejectsBadArguments) {
  const std::vector<double> x = sine(1000, 1.0, 1.0);
  const double nan = std::nan("");
  expect_invalid_argument([&] { paper_reference(x, 0.0); }, "zero rate");
  expect_invalid_argument([&] { paper_reference(x, -1000.0); }, "negative rate");
  expect_invalid_argument([&] { paper_reference(x, nan); }, "NaN rate");
  expect_invalid_argument(
      [&] {
        paper_reference(x, kRateHz, {20000.0, 500.0, 5});
      },
      "cutoff at Nyquist");
  expect_invalid_argument(
      [&] {
        paper_reference(x, kRateHz, {20000.0, 600.0, 5});
      },
      "cutoff above Nyquist");
  expect_invalid_argument([&] { paper_reference(x, kRateHz, {20000.0, 0.0, 5}); }, "zero cutoff");
  expect_invalid_argument([&] { paper_reference(x, kRateHz, {20000.0, 50.0, 0}); }, "order 0");
  expect_invalid_argument([&] { paper_reference(x, kRateHz, {20000.0, 50.0, -3}); }, "order -3");
  expect_invalid_argument([&] { paper_reference(x, kRateHz, {0.0, 50.0, 5}); }, "zero counts");
  expect_invalid_argument(
      [&] {
        paper_reference(x, kRateHz, {-20000.0, 50.0, 5});
      },
      "negative counts");
  std::vector<double> with_nan = x;
  with_nan[17] = nan;
  expect_invalid_argument([&] { paper_reference(with_nan, kRateHz); }, "NaN position");

  const std::size_t pad = filtfilt_padding(butterworth_lowpass(kOrder, kCutoffHz, kRateHz));
  expect_invalid_argument([&] { paper_reference(std::vector<double>(pad, 0.0), kRateHz); },
                          "as many samples as the padding");
  expect_invalid_argument([&] { paper_reference({}, kRateHz); }, "no samples");
  EXPECT_NO_THROW(paper_reference(std::vector<double>(pad + 1, 0.0), kRateHz));
}

TEST(BuildingBlocks, RejectBadArguments) {
  const auto sections = butterworth_lowpass(kOrder, kCutoffHz, kRateHz);
  expect_invalid_argument([] { butterworth_lowpass(0, 50.0, 1000.0); }, "order 0");
  expect_invalid_argument([] { butterworth_lowpass(5, 500.0, 1000.0); }, "cutoff at Nyquist");
  expect_invalid_argument([] { butterworth_lowpass(5, -1.0, 1000.0); }, "negative cutoff");
  expect_invalid_argument([] { butterworth_lowpass(5, 50.0, 0.0); }, "zero rate");
  expect_invalid_argument([&] { filtfilt(sections, std::vector<double>(217, 1.0)); },
                          "short filtfilt");
  expect_invalid_argument([&] { filtfilt(sections, std::vector<double>(21, 1.0), 21); },
                          "short filtfilt with padlen");
  expect_invalid_argument([] { differentiate({1.0, 2.0}, 1000.0); }, "2-sample derivative");
  expect_invalid_argument([] { differentiate({1.0, 2.0, 3.0}, 0.0); }, "derivative at rate 0");
  expect_invalid_argument(
      [] {
        second_derivative({1.0, 2.0, 3.0}, 1000.0);
      },
      "3-sample second derivative");
  expect_invalid_argument(
      [] {
        second_derivative({1.0, 2.0, 3.0, 4.0}, -1.0);
      },
      "second derivative at negative rate");
}

}  // namespace
}  // namespace edgestamp
