# skip: auto against every fixed skip, on the paper's experiment (examples/paper_experiment.yaml):
# 100-line encoder x4 with datasheet-typical errors, 50 ns clock, 1 kHz, n = 5, m = 2, 1 Hz sines.
# docs/time_stamping.md, "Automatic skip", has the table this gives.
#
#   ./build/bin/edgestamp compare examples/auto_skip.yaml
reference: exact
warmup_s: 1.0
baseline: ts[skip=0]
card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 10
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, eccentricity_arcmin: 0, seed: 1}
  profile: {type: sine, frequency_hz: 1, amplitude_rad: pi/2}
estimators:
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts_auto, type: time_stamping, events: 5, order: 2, skip: auto}
scenarios:
  - {name: A_pi_16, card: {profile: {amplitude_rad: pi/16}}}
  - {name: A_pi_4, card: {profile: {amplitude_rad: pi/4}}}
  - {name: A_pi_2, card: {profile: {amplitude_rad: pi/2}}}
  - {name: A_pi, card: {profile: {amplitude_rad: pi}}}
sweep:
  estimators.ts.skip: [0, 1, 2, 3, 4, 5, 7, 10, 15, 20]
