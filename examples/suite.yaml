# A scenario suite and a ranking (issue 7): every estimator on the motions an encoder meets,
# with the datasheet-typical errors of a HEDS-5540 (100 lines, x4), and the hardest of them
# again at the datasheet maxima. Parameters that trade noise against lag (the fixed skip σ,
# the PLL's bandwidth) are tuned per scenario by the tool: each scenario ranks every estimator
# at its best grid value, so the comparison is fair to the ones that need tuning.
#
#   ./build/bin/edgestamp compare examples/suite.yaml
#
# Prints the ranking per scenario and overall; writes ranking.csv, overall_ranking.csv and
# tuning.csv (docs/compare.md). Runs in simulated time: a few seconds in all.

reference: exact
warmup_s: 1.0
traces: ranked  # per-sample CSVs for the ranked estimators only, not every grid point

card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 5
  # HEDS-5540 datasheet-typical errors (as in paper_experiment.yaml)
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, eccentricity_arcmin: 0, seed: 1}
  # No profile here: each scenario gives its whole profile (a merged one would keep the
  # sine's keys in a trapezoid).

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}  # σ tuned below
  - {name: ts_auto, type: time_stamping, events: 5, order: 2, skip: auto}
  - {name: ts_calibrated, type: time_stamping, events: 5, order: 2, skip: 0, calibrate: true}
  - {name: pll, type: pll, order: 2, bandwidth_hz: 20}  # bandwidth tuned below; no acceleration
  - {name: pll3, type: pll, order: 3, bandwidth_hz: 20}  # with an acceleration state
  - {name: edge_time, type: edge_time}
  # The event-driven Kalman filter on the edges (issue 17), defaults only.
  - {name: edge_kalman, type: edge_kalman}

tune:
  estimators.ts.skip: [0, 1, 2, 3, 4, 5, 7, 10, 15]
  # A PLL is stable up to rate_hz / (2 pi order): 79.6 Hz at order 2, 53 Hz at order 3.
  estimators.pll.bandwidth_hz: [2, 5, 10, 20, 40, 70]
  estimators.pll3.bandwidth_hz: [2, 5, 10, 20, 40, 50]

scenarios:
  # The paper's four amplitudes at 1 Hz (Merry et al. 2010, section 5).
  - {name: sine_pi_16, card: {profile: {type: sine, amplitude_rad: pi/16, frequency_hz: 1}}}
  - {name: sine_pi_4, card: {profile: {type: sine, amplitude_rad: pi/4, frequency_hz: 1}}}
  - {name: sine_pi_2, card: {profile: &sine_pi_2 {type: sine, amplitude_rad: pi/2,
                                                  frequency_hz: 1}}}
  - {name: sine_pi, card: {profile: {type: sine, amplitude_rad: pi, frequency_hz: 1}}}
  # Other frequencies: fast and small, slow and large.
  - {name: sine_pi_8_5hz, card: {profile: {type: sine, amplitude_rad: pi/8, frequency_hz: 5}}}
  - {name: sine_pi_0.25hz, card: {profile: {type: sine, amplitude_rad: pi, frequency_hz: 0.25}}}
  # A point-to-point move: one revolution out, dwell, back, dwell.
  - name: trapezoid
    card:
      profile: &trapezoid {type: trapezoid, distance_rad: 2*pi, v_max_rad_s: 8,
                           a_max_rad_s2: 40, dwell_s: 0.5}
  # Standstill with a vibration of about 1.3 counts: the axis sits across a few edges.
  - name: vibration
    card: {profile: {type: vibration, amplitude_rad: 0.02, frequency_hz: 15}}
  # A linear sweep from 0.5 to 8 Hz over 4 s.
  - name: chirp
    card: {profile: {type: chirp, amplitude_rad: 0.3, f0_hz: 0.5, f1_hz: 8, sweep_s: 4}}
  # Direction reversals: a sine of 2 counts, and a short back-and-forth move.
  - name: reversal_sine
    card: {profile: {type: sine, amplitude_rad: 0.03, frequency_hz: 2}}
  - name: reversal_trapezoid
    card:
      profile: &reversal {type: trapezoid, distance_rad: 0.5, v_max_rad_s: 4,
                          a_max_rad_s2: 40, dwell_s: 0.1}
  # The same motions at the datasheet maxima: cycle 5.5, pulse width 30, phase 15 °e
  # (HEDS-9040/9140 family, whose optics the HEDS-5540 shares; /work/shared/notes/anchors.md).
  - name: sine_pi_2_max
    card:
      errors: &maxima {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15,
                       eccentricity_arcmin: 0, seed: 1}
      profile: *sine_pi_2
  - {name: trapezoid_max, card: {errors: *maxima, profile: *trapezoid}}
  - {name: reversal_trapezoid_max, card: {errors: *maxima, profile: *reversal}}
