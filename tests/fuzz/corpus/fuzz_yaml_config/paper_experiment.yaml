# The experiment of Merry, van de Molengraft, Steinbuch (Mechatronics 2010), section 5:
# a 100-line encoder with x4 decoding (HEDS-5540, datasheet-typical errors), 50 ns capture
# clock, 1 kHz controller, time stamping with n = 5 events and order m = 2, sine references
# of 1 Hz at four amplitudes, skip sigma from 0 to 20.
#
#   ./build/bin/edgestamp compare examples/paper_experiment.yaml

reference: exact      # or `paper`: a 5000-line reference encoder, zero-phase 50 Hz low-pass
warmup_s: 1.0
baseline: ts[skip=0]  # improvements are relative to time stamping without skip, as in the paper

card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 10
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, eccentricity_arcmin: 0, seed: 1}
  profile: {type: sine, frequency_hz: 1, amplitude_rad: pi/2}

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}

scenarios:
  - {name: A_pi_16, card: {profile: {amplitude_rad: pi/16}}}
  - {name: A_pi_4, card: {profile: {amplitude_rad: pi/4}}}
  - {name: A_pi_2, card: {profile: {amplitude_rad: pi/2}}}
  - {name: A_pi, card: {profile: {amplitude_rad: pi}}}

sweep:
  estimators.ts.skip: [0, 1, 2, 3, 4, 5, 10, 20]
