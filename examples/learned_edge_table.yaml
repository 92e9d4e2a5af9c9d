# The learned edge-error table against the simulator's true one (README, docs/images/suite_edge_calibration.png):
# sigma 0 with calibrate: true at the HEDS-5540 datasheet maxima, 20 s of a 1 Hz sine.
#
#   ./build/bin/edgestamp compare examples/learned_edge_table.yaml --out results/learned --no-plots
#   /usr/bin/python3 scripts/plot_suite.py results/learned --calibration sine_pi_2_max=examples/learned_edge_table.csv
#
# calibration_file is relative to this file's folder: the table lands in examples/ wherever
# the command runs.

reference: exact
warmup_s: 5.0
card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 20
  errors: {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15, eccentricity_arcmin: 0, seed: 1}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
  - {name: ts0_calibrated, type: time_stamping, events: 5, order: 2, skip: 0, calibrate: true, calibration_file: learned_edge_table.csv}
scenarios:
  - {name: sine_pi_2_max}
