# Online edge calibration: sigma = 0 with calibrate: true against sigma = 3 without, on the
# paper's experiment; the first 5 s (warm-up, about five passes over every edge) are not scored.
# docs/time_stamping.md, "Online edge calibration", has the table this gives.
#
#   ./build/bin/edgestamp compare examples/edge_calibration.yaml
reference: exact
warmup_s: 5.0
baseline: ts[skip=3]
card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 20
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, eccentricity_arcmin: 0, seed: 1}
  profile: {type: sine, frequency_hz: 1, amplitude_rad: pi/2}
estimators:
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts0_cal, type: time_stamping, events: 5, order: 2, skip: 0, calibrate: true}
  - {name: ts_auto_cal, type: time_stamping, events: 5, order: 2, skip: auto, calibrate: true}
scenarios:
  - {name: A_pi_16, card: {profile: {amplitude_rad: pi/16}}}
  - {name: A_pi_4, card: {profile: {amplitude_rad: pi/4}}}
  - {name: A_pi_2, card: {profile: {amplitude_rad: pi/2}}}
  - {name: A_pi, card: {profile: {amplitude_rad: pi}}}
sweep:
  estimators.ts.skip: [0, 3]
