#include "edgestamp/sim/encoder_model.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "edgestamp/core/error.hpp"

namespace edgestamp::sim {
namespace {

constexpr double kDegPerCount = 90.0;
constexpr double kArcminPerRev = 360.0 * 60.0;

std::string show(double value) {
  std::ostringstream out;
  out << std::setprecision(12) << value;
  return out.str();
}

void require_magnitude(const char* key, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw Error(std::string("encoder: ") + key + " = " + show(value) +
                " is out of range (must be finite and >= 0)");
  }
}

void validate(std::int64_t lines, const EncoderErrors& errors) {
  if (lines < 1 || lines > EncoderModel::kMaxLines) {
    throw Error("encoder: lines = " + std::to_string(lines) + " is out of range [1, " +
                std::to_string(EncoderModel::kMaxLines) + "]");
  }
  require_magnitude("cycle_deg", errors.cycle_deg);
  require_magnitude("pulse_width_deg", errors.pulse_width_deg);
  require_magnitude("phase_deg", errors.phase_deg);
  require_magnitude("eccentricity_arcmin", errors.eccentricity_arcmin);
  require_magnitude("eccentricity2_arcmin", errors.eccentricity2_arcmin);
  require_magnitude("slit_width_deg", errors.slit_width_deg);
  // Neighbouring edges are 90 °e apart nominally; the worst case of the signs and line offsets
  // brings them C + P + phi closer. Eccentricity is a sine over a revolution, so between
  // neighbours it moves by at most 2 pi E / 21600 counts = pi E / 120 °e. The bound below is
  // conservative (it counts phi twice) and keeps every neighbour gap positive. The twice-per-
  // revolution term moves neighbours twice as much per count; a slit's width moves its falling
  // edges by up to W/2 against the rising edge before them.
  const double eccentricity_step_deg =
      std::numbers::pi * (errors.eccentricity_arcmin + 2.0 * errors.eccentricity2_arcmin) / 120.0;
  const double bound_deg = errors.cycle_deg / 2.0 + errors.pulse_width_deg / 2.0 +
                           errors.phase_deg + errors.slit_width_deg / 2.0 + eccentricity_step_deg;
  if (!(bound_deg < 45.0)) {
    throw Error(
        "encoder: errors too large: edges would cross (cycle/2 + pulse_width/2 + phase + "
        "slit_width/2 + eccentricity step must stay below 45 °e; cycle_deg = " +
        show(errors.cycle_deg) + ", pulse_width_deg = " + show(errors.pulse_width_deg) +
        ", phase_deg = " + show(errors.phase_deg) +
        ", slit_width_deg = " + show(errors.slit_width_deg) +
        ", eccentricity_arcmin = " + show(errors.eccentricity_arcmin) +
        ", eccentricity2_arcmin = " + show(errors.eccentricity2_arcmin) + " give " +
        show(bound_deg) + " °e)");
  }
}

int draw_sign(std::mt19937_64& generator) { return (generator() >> 63) != 0 ? 1 : -1; }

double draw_unit(std::mt19937_64& generator) {
  return static_cast<double>(generator() >> 11) * 0x1.0p-53;
}

}  // namespace

EncoderModel::EncoderModel(std::int64_t lines, const EncoderErrors& errors)
    : lines_(lines), counts_per_rev_(0), errors_(errors) {
  validate(lines, errors);
  counts_per_rev_ = 4 * lines;

  std::mt19937_64 generator(errors.seed);
  pulse_sign_a_ = draw_sign(generator);
  pulse_sign_b_ = draw_sign(generator);
  phase_sign_ = draw_sign(generator);
  eccentricity_phase_rad_ = 2.0 * std::numbers::pi * draw_unit(generator);

  const double c = errors.cycle_deg;
  const double p = errors.pulse_width_deg;
  const double phi = errors.phase_deg;
  const double half_a_deg = pulse_sign_a_ * p / 2.0;
  const double half_b_deg = pulse_sign_b_ * p / 2.0;
  const double phase_shift_deg = phase_sign_ * phi;
  // Per edge k of a line, the pulse-width and phase contribution; each term is added only when
  // its magnitude is non-zero so an ideal encoder's table is +0.0 everywhere, not -0.0.
  double within_line_deg[4] = {0.0, 0.0, 0.0, 0.0};
  if (p != 0.0) {
    within_line_deg[0] = -half_a_deg;
    within_line_deg[1] = -half_b_deg;
    within_line_deg[2] = half_a_deg;
    within_line_deg[3] = half_b_deg;
  }
  if (phi != 0.0) {
    within_line_deg[1] += phase_shift_deg;
    within_line_deg[3] += phase_shift_deg;
  }

  const double eccentricity_counts =
      errors.eccentricity_arcmin * static_cast<double>(counts_per_rev_) / kArcminPerRev;
  const double rad_per_count = 2.0 * std::numbers::pi / static_cast<double>(counts_per_rev_);

  offsets_counts_.assign(static_cast<std::size_t>(counts_per_rev_), 0.0);
  for (std::int64_t line = 0; line < lines; ++line) {
    // Drawn even when C == 0 so the draw sequence never depends on the magnitudes.
    const double eps_deg = c * (draw_unit(generator) - 0.5);
    for (std::int64_t k = 0; k < 4; ++k) {
      const std::int64_t edge = 4 * line + k;
      double offset_deg = within_line_deg[k];
      if (c != 0.0) offset_deg += eps_deg;
      double offset_counts = offset_deg / kDegPerCount;
      if (eccentricity_counts != 0.0) {
        const double theta_rad = rad_per_count * static_cast<double>(edge);
        offset_counts += eccentricity_counts * std::sin(theta_rad + eccentricity_phase_rad_);
      }
      offsets_counts_[static_cast<std::size_t>(edge)] = offset_counts;
    }
  }

  // The terms added later (twice per revolution, slit width) draw after all the others and
  // are added only when non-zero, so a disc without them is the same table bit for bit.
  eccentricity2_phase_rad_ = 2.0 * std::numbers::pi * draw_unit(generator);
  const double eccentricity2_counts =
      errors.eccentricity2_arcmin * static_cast<double>(counts_per_rev_) / kArcminPerRev;
  const double w = errors.slit_width_deg;
  for (std::int64_t line = 0; line < lines; ++line) {
    const double width_deg = w * (draw_unit(generator) - 0.5);
    for (std::int64_t k = 0; k < 4; ++k) {
      const std::int64_t edge = 4 * line + k;
      double& offset_counts = offsets_counts_[static_cast<std::size_t>(edge)];
      if (w != 0.0 && k >= 2) offset_counts += width_deg / kDegPerCount;  // falling edges
      if (eccentricity2_counts != 0.0) {
        const double theta_rad = rad_per_count * static_cast<double>(edge);
        offset_counts +=
            eccentricity2_counts * std::sin(2.0 * theta_rad + eccentricity2_phase_rad_);
      }
    }
  }
}

EncoderModel EncoderModel::ideal(std::int64_t lines) {
  return EncoderModel(lines, EncoderErrors{0.0, 0.0, 0.0, 0.0, 1, 0.0, 0.0});
}

double EncoderModel::counts_per_rad() const {
  return static_cast<double>(counts_per_rev_) / (2.0 * std::numbers::pi);
}

}  // namespace edgestamp::sim
