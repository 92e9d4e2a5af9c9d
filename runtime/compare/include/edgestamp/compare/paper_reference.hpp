// The reference the paper (Merry et al., time stamping with skip, section 5) evaluates the
// estimators against: a high-resolution encoder's position, sampled at the controller rate,
// filtered off-line anti-causally by a 5th-order 50 Hz low-pass L(s), then X_ref = L X,
// V_ref = s X_ref, A_ref = s V_ref. The building blocks are exposed so that tests can check each
// against its own defining property.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace edgestamp {

struct ReferenceSignals {
  std::vector<double> position_rad;
  std::vector<double> velocity_rad_s;
  std::vector<double> acceleration_rad_s2;
};

struct PaperReferenceSettings {
  // Heidenhain ROD-426: 5000 lines, quadrature-decoded x4.
  double counts_per_rev = 20000.0;
  double cutoff_hz = 50.0;
  int order = 5;
};

// positions_rad: the true position at each sample, sampled uniformly at rate_hz. The result has
// one value per sample in each signal; near the ends the acceleration is only as good as the odd
// extension (see filtfilt()), so start and end at rest or discard a warm-up. Throws
// std::invalid_argument for rate_hz <= 0, counts_per_rev <= 0, cutoff_hz outside (0, rate_hz / 2),
// order < 1, a non-finite position, or fewer samples than filtfilt_padding() + 1.
ReferenceSignals paper_reference(const std::vector<double>& positions_rad, double rate_hz,
                                 const PaperReferenceSettings& settings = {});

// What a counter reports: floor(x * counts_per_rev / 2 pi) is the lower edge of the count's
// interval, so the returned position is that count plus half a count, which makes the
// quantization error zero-mean (uniform in [-q/2, q/2)) instead of biased by -q/2.
double quantize_position_rad(double position_rad, double counts_per_rev);

// Direct form II transposed, a0 normalised to 1. A first-order section has b2 = a2 = 0.
struct SecondOrderSection {
  double b0, b1, b2;
  double a1, a2;
};

// Digital Butterworth low-pass as a cascade of sections: bilinear transform of the analog
// prototype with the cutoff pre-warped, so |H| is exactly 1/sqrt(2) at cutoff_hz (not only in the
// analog domain). Odd order => the first section is the first-order one; the rest follow in order
// of increasing Q. Sections rather than one transfer function because the roots of a high-order
// polynomial are sensitive to rounding of its coefficients, and the poles of a low cutoff cluster
// near z = 1 where that matters most.
// Throws std::invalid_argument for order < 1, rate_hz <= 0, cutoff_hz outside (0, rate_hz / 2).
std::vector<SecondOrderSection> butterworth_lowpass(int order, double cutoff_hz, double rate_hz);

// H(e^{j 2 pi f / rate}) of the cascade.
std::complex<double> frequency_response(const std::vector<SecondOrderSection>& sections,
                                        double frequency_hz, double rate_hz);

// Causal filtering from rest (zero initial state), like scipy.signal.sosfilt.
std::vector<double> filter(const std::vector<SecondOrderSection>& sections,
                           const std::vector<double>& input);

// Samples filtfilt() pads each end with: the larger of scipy's rule, 3 * (2 * sections + 1) taps,
// and the samples the slowest pole needs to decay by 1e-9. Each pass starts from a steady state
// for a constant, but the padded signal has a slope there, and that mismatch rings out with the
// slowest pole; scipy's 21 samples leave it in the data. Measured for the paper's filter (50 Hz at
// 1 kHz, slowest |p| = 0.909, 217 samples instead of 21) on a pi/2 rad, 1 Hz sine starting at a
// zero crossing: the worst error over the first 100 ms drops from 4.7e-4 rad, 0.26 rad/s and
// 56 rad/s^2 to 3e-15 rad, 1.3e-4 rad/s and 1.2e-4 rad/s^2 (the differences' truncation error).
std::size_t filtfilt_padding(const std::vector<SecondOrderSection>& sections);

// Zero-phase filtering: forward, then backward over the reversed output, so the response is
// |H|^2 with no delay. Each end is padded with its odd extension (2 x[0] - x[k]), which continues
// the signal's value and slope so the edge does not look like a step, and each pass starts from
// the filter's steady state for its first padded sample, as scipy.signal.sosfiltfilt does (the
// three-argument form with padlen = 21 reproduces scipy's filtfilt for 3 sections). The odd
// extension flips the curvature's sign, so within a few time constants of an end where the
// acceleration is not zero the filtered acceleration is pulled towards zero: start and end a
// recording at rest or at constant velocity, or discard the ends. Throws std::invalid_argument
// when input has no more than padlen samples.
std::vector<double> filtfilt(const std::vector<SecondOrderSection>& sections,
                             const std::vector<double>& input);
std::vector<double> filtfilt(const std::vector<SecondOrderSection>& sections,
                             const std::vector<double>& input, std::size_t padlen);

// d/dt by central differences (x[i+1] - x[i-1]) * rate / 2, second-order accurate; the ends use
// the second-order one-sided stencils (-3 x0 + 4 x1 - x2) * rate / 2 and its mirror, so the error
// order does not drop at the edges. Symmetric inside, so it adds no delay. Throws
// std::invalid_argument for rate_hz <= 0 or fewer than 3 samples.
std::vector<double> differentiate(const std::vector<double>& samples, double rate_hz);

// d2/dt2 by the three-point second difference (x[i+1] - 2 x[i] + x[i-1]) * rate^2, not by
// differentiating the central-difference velocity again: that wider stencil
// (x[i+2] - 2 x[i] + x[i-2]) * rate^2 / 4 has four times the truncation error (h^2/3 vs h^2/12
// times x'''') and a gain of sin^2(w h)/(w h)^2 instead of 4 sin^2(w h/2)/(w h)^2 against the
// ideal s^2, i.e. it attenuates the passband up to the 50 Hz cutoff four times as much. Ends use
// the second-order one-sided (2 x0 - 5 x1 + 4 x2 - x3) * rate^2 and its mirror. Throws
// std::invalid_argument for rate_hz <= 0 or fewer than 4 samples.
std::vector<double> second_derivative(const std::vector<double>& samples, double rate_hz);

}  // namespace edgestamp
