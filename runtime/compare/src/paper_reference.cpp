#include "edgestamp/compare/paper_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace edgestamp {
namespace {

void require_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("sample rate must be positive and finite, got " +
                                std::to_string(rate_hz) + " Hz");
  }
}

struct SectionState {
  double z1 = 0.0;
  double z2 = 0.0;
};

double dc_gain(const SecondOrderSection& s) { return (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2); }

// The states in which the cascade's output stays constant for a constant input `level`: starting
// each pass there instead of at rest keeps the padded edge from ringing (scipy's sosfilt_zi).
std::vector<SectionState> steady_state(const std::vector<SecondOrderSection>& sections,
                                       double level) {
  std::vector<SectionState> states;
  states.reserve(sections.size());
  double input = level;
  for (const SecondOrderSection& s : sections) {
    const double output = dc_gain(s) * input;
    const double z2 = s.b2 * input - s.a2 * output;
    states.push_back({s.b1 * input - s.a1 * output + z2, z2});
    input = output;
  }
  return states;
}

void run_cascade(const std::vector<SecondOrderSection>& sections, std::vector<SectionState> states,
                 std::vector<double>& signal) {
  for (double& x : signal) {
    double v = x;
    for (std::size_t k = 0; k < sections.size(); ++k) {
      const SecondOrderSection& s = sections[k];
      SectionState& z = states[k];
      const double y = s.b0 * v + z.z1;
      z.z1 = s.b1 * v - s.a1 * y + z.z2;
      z.z2 = s.b2 * v - s.a2 * y;
      v = y;
    }
    x = v;
  }
}

}  // namespace

double quantize_position_rad(double position_rad, double counts_per_rev) {
  const double count = std::floor(position_rad * counts_per_rev / (2.0 * std::numbers::pi));
  return (count + 0.5) * (2.0 * std::numbers::pi / counts_per_rev);
}

std::vector<SecondOrderSection> butterworth_lowpass(int order, double cutoff_hz, double rate_hz) {
  if (order < 1) {
    throw std::invalid_argument("filter order must be at least 1, got " + std::to_string(order));
  }
  require_rate(rate_hz);
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < rate_hz / 2.0)) {
    throw std::invalid_argument(
        "cutoff must lie in (0, Nyquist = " + std::to_string(rate_hz / 2.0) + ") Hz, got " +
        std::to_string(cutoff_hz) + " Hz");
  }
  // Pre-warped analog cutoff, in units of 2 * rate (the bilinear transform's s = 2 rate
  // (z-1)/(z+1)).
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double k2 = k * k;
  std::vector<SecondOrderSection> sections;
  if (order % 2 == 1) {
    // 1 / (s + 1) at the pre-warped cutoff.
    const double norm = 1.0 / (k + 1.0);
    sections.push_back({k * norm, k * norm, 0.0, (k - 1.0) * norm, 0.0});
  }
  // Conjugate pole pairs of the prototype at angles pi/2 + pi (2 j + 1) / (2 order) from the
  // real axis: 1 / (s^2 + s / Q + 1) with 1 / Q = 2 sin(pi (2 j + 1) / (2 order)); j ascending
  // gives Q ascending.
  for (int j = order / 2 - 1; j >= 0; --j) {
    const double inv_q =
        2.0 * std::sin(std::numbers::pi * (2.0 * j + 1.0) / (2.0 * static_cast<double>(order)));
    const double norm = 1.0 / (1.0 + k * inv_q + k2);
    const double b0 = k2 * norm;
    sections.push_back({b0, 2.0 * b0, b0, 2.0 * (k2 - 1.0) * norm, (1.0 - k * inv_q + k2) * norm});
  }
  return sections;
}

std::complex<double> frequency_response(const std::vector<SecondOrderSection>& sections,
                                        double frequency_hz, double rate_hz) {
  require_rate(rate_hz);
  const std::complex<double> z_inv =
      std::polar(1.0, -2.0 * std::numbers::pi * frequency_hz / rate_hz);
  std::complex<double> h = 1.0;
  for (const SecondOrderSection& s : sections) {
    h *= (s.b0 + z_inv * (s.b1 + z_inv * s.b2)) / (1.0 + z_inv * (s.a1 + z_inv * s.a2));
  }
  return h;
}

std::vector<double> filter(const std::vector<SecondOrderSection>& sections,
                           const std::vector<double>& input) {
  std::vector<double> output = input;
  run_cascade(sections, std::vector<SectionState>(sections.size()), output);
  return output;
}

std::size_t filtfilt_padding(const std::vector<SecondOrderSection>& sections) {
  const std::size_t taps_rule = 3 * (2 * sections.size() + 1);
  double slowest_pole = 0.0;
  for (const SecondOrderSection& s : sections) {
    // Roots of z^2 + a1 z + a2 (a first-order section's second root is 0).
    const std::complex<double> root = std::sqrt(std::complex<double>(s.a1 * s.a1 - 4.0 * s.a2));
    slowest_pole =
        std::max({slowest_pole, std::abs(0.5 * (-s.a1 + root)), std::abs(0.5 * (-s.a1 - root))});
  }
  if (!(slowest_pole > 0.0) || !(slowest_pole < 1.0)) {
    // FIR (nothing rings) or not stable (nothing settles): the taps rule is all there is.
    return taps_rule;
  }
  constexpr double kResidual = 1e-9;
  const double settle = std::ceil(std::log(kResidual) / std::log(slowest_pole));
  return std::max(taps_rule, static_cast<std::size_t>(settle));
}

std::vector<double> filtfilt(const std::vector<SecondOrderSection>& sections,
                             const std::vector<double>& input) {
  return filtfilt(sections, input, filtfilt_padding(sections));
}

std::vector<double> filtfilt(const std::vector<SecondOrderSection>& sections,
                             const std::vector<double>& input, std::size_t pad) {
  const std::size_t n = input.size();
  if (n <= pad) {
    throw std::invalid_argument("filtfilt needs more than " + std::to_string(pad) +
                                " samples to pad each end, got " + std::to_string(n));
  }
  std::vector<double> padded;
  padded.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) {
    padded.push_back(2.0 * input.front() - input[i]);
  }
  padded.insert(padded.end(), input.begin(), input.end());
  for (std::size_t i = 1; i <= pad; ++i) {
    padded.push_back(2.0 * input.back() - input[n - 1 - i]);
  }

  run_cascade(sections, steady_state(sections, padded.front()), padded);
  std::reverse(padded.begin(), padded.end());
  run_cascade(sections, steady_state(sections, padded.front()), padded);
  std::reverse(padded.begin(), padded.end());

  const auto first = padded.begin() + static_cast<std::ptrdiff_t>(pad);
  return {first, first + static_cast<std::ptrdiff_t>(n)};
}

std::vector<double> differentiate(const std::vector<double>& samples, double rate_hz) {
  require_rate(rate_hz);
  const std::size_t n = samples.size();
  if (n < 3) {
    throw std::invalid_argument("differentiation needs at least 3 samples, got " +
                                std::to_string(n));
  }
  const double half_rate = 0.5 * rate_hz;
  const std::vector<double>& x = samples;
  std::vector<double> d(n);
  d[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) * half_rate;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    d[i] = (x[i + 1] - x[i - 1]) * half_rate;
  }
  d[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) * half_rate;
  return d;
}

std::vector<double> second_derivative(const std::vector<double>& samples, double rate_hz) {
  require_rate(rate_hz);
  const std::size_t n = samples.size();
  if (n < 4) {
    throw std::invalid_argument("second derivative needs at least 4 samples, got " +
                                std::to_string(n));
  }
  const double rate2 = rate_hz * rate_hz;
  const std::vector<double>& x = samples;
  std::vector<double> d(n);
  d[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) * rate2;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    d[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) * rate2;
  }
  d[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) * rate2;
  return d;
}

ReferenceSignals paper_reference(const std::vector<double>& positions_rad, double rate_hz,
                                 const PaperReferenceSettings& settings) {
  require_rate(rate_hz);
  if (!(settings.counts_per_rev > 0.0) || !std::isfinite(settings.counts_per_rev)) {
    throw std::invalid_argument("counts per revolution must be positive and finite, got " +
                                std::to_string(settings.counts_per_rev));
  }
  const std::vector<SecondOrderSection> sections =
      butterworth_lowpass(settings.order, settings.cutoff_hz, rate_hz);
  const std::size_t pad = filtfilt_padding(sections);
  if (positions_rad.size() <= pad) {
    throw std::invalid_argument("the reference filter needs more than " + std::to_string(pad) +
                                " samples, got " + std::to_string(positions_rad.size()));
  }

  // Filtered as deviations from the first quantized sample, then shifted back: L has unit DC
  // gain, so this is the same signal, but the rounding no longer scales with the absolute
  // position (many revolutions in), and a standstill filters to exactly zero deviation instead of
  // rounding noise that the second difference would amplify by rate^2.
  std::vector<double> deviation_rad(positions_rad.size());
  double offset_rad = 0.0;
  for (std::size_t i = 0; i < positions_rad.size(); ++i) {
    if (!std::isfinite(positions_rad[i])) {
      throw std::invalid_argument("position sample " + std::to_string(i) + " is not finite");
    }
    const double quantized_rad = quantize_position_rad(positions_rad[i], settings.counts_per_rev);
    if (i == 0) {
      offset_rad = quantized_rad;
    }
    deviation_rad[i] = quantized_rad - offset_rad;
  }
  const std::vector<double> smoothed_rad = filtfilt(sections, deviation_rad);

  ReferenceSignals reference;
  reference.velocity_rad_s = differentiate(smoothed_rad, rate_hz);
  reference.acceleration_rad_s2 = second_derivative(smoothed_rad, rate_hz);
  reference.position_rad.resize(smoothed_rad.size());
  std::transform(smoothed_rad.begin(), smoothed_rad.end(), reference.position_rad.begin(),
                 [offset_rad](double d) { return offset_rad + d; });
  return reference;
}

}  // namespace edgestamp
