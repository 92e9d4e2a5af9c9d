// Where the edges of a real rotary optical incremental encoder sit, decoded x4.
//
// Line l (0..lines-1) carries edges e = 4l + k, nominally at e counts (90 °e per count):
// k = 0 A rising, 1 B rising, 2 A falling, 3 B falling. The errors are those a HEDS-9040 class
// datasheet specifies (typical values are the defaults):
//   cycle       line l starts at eps_l °e, eps_l uniform in [-C/2, C/2), so every cycle is
//               360 ± C °e long; all four edges of the line move with it;
//   pulse width channel A is high for 180 + s_A P °e, centred (A rising -s_A P/2, A falling
//               180 + s_A P/2); channel B the same with s_B around its own centre;
//   phase       every B edge moves by s_phase * phi;
//   eccentricity E sin(theta + phi0) arcmin with theta the nominal mechanical angle of the edge;
//   twice per revolution
//               E2 sin(2 theta + phi2) arcmin: a tilted or elliptic disc;
//   slit width  slit l is w_l wider, w_l uniform in [-W/2, W/2): the falling edges of both
//               channels (which read the slit's trailing side) move by w_l, the rising ones stay.
//               The cycle error above is each slit's random position; this is its random size.
//
// Random draws, all from std::mt19937_64(seed), taken in this order and always all of them, so
// that changing one magnitude leaves the other drawn values unchanged:
//   1. s_A, 2. s_B, 3. s_phase: +1 if the draw's top bit is set, else -1;
//   4. phi0 = 2 pi u;
//   5 .. 4+lines. eps_l = C (u - 1/2) for l = 0, 1, ..., lines-1;
//   5+lines. phi2 = 2 pi u;
//   6+lines .. 5+2 lines. w_l = W (u - 1/2) for l = 0, 1, ..., lines-1;
// (the draws added with E2 and W come after the others: every earlier disc is unchanged)
// with u = (draw >> 11) * 2^-53 in [0, 1). The standard distributions are not used because their
// output differs between standard libraries; these tables are the same everywhere.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace edgestamp::sim {

struct EncoderErrors {
  double cycle_deg = 3.0;            // C: line spacing error, peak-to-peak per line start
  double pulse_width_deg = 7.0;      // P: duty-cycle error of each channel
  double phase_deg = 2.0;            // phi: A/B quadrature error
  double eccentricity_arcmin = 0.0;  // E: once-per-revolution amplitude
  std::uint64_t seed = 1;
  double eccentricity2_arcmin = 0.0;  // E2: twice-per-revolution amplitude
  double slit_width_deg = 0.0;        // W: random width of each slit, peak-to-peak
};

class EncoderModel {
 public:
  static constexpr std::int64_t kMaxLines = 10'000'000;

  // Throws edgestamp::Error naming the key (lines, cycle_deg, pulse_width_deg, phase_deg,
  // eccentricity_arcmin) and its value when out of range, or when the errors are large enough
  // that neighbouring edges could swap order. Allocates 4 * lines doubles.
  EncoderModel(std::int64_t lines, const EncoderErrors& errors);
  static EncoderModel ideal(std::int64_t lines);

  std::int64_t lines() const { return lines_; }
  std::int64_t counts_per_rev() const { return counts_per_rev_; }
  double counts_per_rad() const;
  const EncoderErrors& errors() const { return errors_; }

  // True position of edge `edge` in counts; O(1) and allocation-free, so usable in loops that
  // must not allocate. Exactly `edge` for an ideal encoder.
  double edge_position_counts(std::int64_t edge) const {
    std::int64_t index = edge % counts_per_rev_;
    if (index < 0) index += counts_per_rev_;
    return static_cast<double>(edge) + offsets_counts_[static_cast<std::size_t>(index)];
  }

  // edge_position_counts(e) - e for the edges of one revolution, index e mod counts_per_rev.
  const std::vector<double>& edge_offsets_counts() const { return offsets_counts_; }

  // The drawn values (see the draw order above).
  int pulse_sign_a() const { return pulse_sign_a_; }
  int pulse_sign_b() const { return pulse_sign_b_; }
  int phase_sign() const { return phase_sign_; }
  double eccentricity_phase_rad() const { return eccentricity_phase_rad_; }
  double eccentricity2_phase_rad() const { return eccentricity2_phase_rad_; }

 private:
  std::int64_t lines_;
  std::int64_t counts_per_rev_;
  EncoderErrors errors_;
  int pulse_sign_a_ = 1;
  int pulse_sign_b_ = 1;
  int phase_sign_ = 1;
  double eccentricity_phase_rad_ = 0.0;
  double eccentricity2_phase_rad_ = 0.0;
  std::vector<double> offsets_counts_;
};

}  // namespace edgestamp::sim
