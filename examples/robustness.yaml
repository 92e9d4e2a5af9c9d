# Encoders and settings nobody tuned for (issue 17): the estimators' defaults were chosen on
# examples/suite.yaml (a HEDS-5540, 100 lines, 20 MHz, 1 kHz). Here another disc and card:
# 500 and 2500 lines, an A/B phase error four times the duty-cycle error, a random width per
# slit, once- and twice-per-revolution eccentricity, a 1 MHz / 16-bit capture timer with
# jitter, and 4 kHz and 20 kHz controllers (where most samples see no new edge). Another seed.
# Tuned parameters (σ, PLL bandwidth) are tuned per scenario as in the suite; `ts_auto`,
# `pll_default` and `edge_kalman` run untuned.
#
#   ./build/bin/edgestamp compare examples/robustness.yaml
#
# Keep examples/suite.yaml as it is: the two together are what a default must hold on.

reference: exact
warmup_s: 1.0
traces: ranked

card:
  type: simulated
  lines: 500
  clock_hz: 1e6
  timestamp_bits: 16
  counter_bits: 16
  rate_hz: 4000
  duration_s: 5
  clock_jitter_ns: 200
  # A/B phase error dominating the duty-cycle error: an edge error that repeats every second
  # edge, which a stride of 2 cancels.
  errors: {cycle_deg: 2, pulse_width_deg: 3, phase_deg: 12, slit_width_deg: 2,
           eccentricity_arcmin: 6, eccentricity2_arcmin: 4, seed: 17}

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 0}  # σ tuned below
  - {name: ts_auto, type: time_stamping, events: 5, order: 2, skip: auto}
  - {name: ts_calibrated, type: time_stamping, events: 5, order: 2, skip: 0, calibrate: true}
  # The PLL's rate_hz (its stability check, kp*T < 1) is each scenario card's rate_hz.
  - {name: pll_default, type: pll}
  - {name: pll, type: pll, order: 2, bandwidth_hz: 20}   # bandwidth tuned below
  - {name: pll3, type: pll, order: 3, bandwidth_hz: 20}
  - {name: edge_time, type: edge_time}
  # The event-driven Kalman filter on the edges (issue 17), defaults only.
  - {name: edge_kalman, type: edge_kalman}

tune:
  estimators.ts.skip: [0, 1, 2, 3, 4, 5, 7, 10, 15, 31]
  # Stable up to rate_hz / (2 pi order): 318 Hz at order 2 and 4 kHz, 212 Hz at order 3.
  estimators.pll.bandwidth_hz: [2, 5, 10, 20, 40, 70, 150]
  estimators.pll3.bandwidth_hz: [2, 5, 10, 20, 40, 70, 150]

scenarios:
  # The paper's amplitudes at 1 Hz on this disc; at pi/16 the phase error dominates.
  - {name: sine_pi_16, card: {profile: {type: sine, amplitude_rad: pi/16, frequency_hz: 1}}}
  - {name: sine_pi_4, card: {profile: {type: sine, amplitude_rad: pi/4, frequency_hz: 1}}}
  - {name: sine_pi, card: {profile: {type: sine, amplitude_rad: pi, frequency_hz: 1}}}
  # 20 kHz: at pi/2 and 1 Hz the axis crosses at most 0.16 edges a sample.
  - name: sine_pi_2_20khz
    card: {rate_hz: 20000, profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}}
  # 2500 lines (10000 counts a revolution) at 20 kHz.
  - name: sine_pi_2_2500lines_20khz
    card: {lines: 2500, rate_hz: 20000,
           profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}}
  # A dither over 2 counts (2 * 2 pi / 2000 rad) at 5 Hz: a position loop holding still.
  - name: dither_2counts
    card: {profile: {type: vibration, amplitude_rad: 0.00628, frequency_hz: 5}}
  # Standstill with a vibration of 1.5 counts at 30 Hz.
  - name: standstill_vibration
    card: {profile: {type: vibration, amplitude_rad: 0.0047, frequency_hz: 30}}
  # Slow constant velocity: 0.03 edges a sample at 4 kHz, 600 counts in the run (under one
  # revolution: an online calibration never completes).
  - name: slow_constant_velocity
    card: {profile: {type: constant_velocity, velocity_rad_s: 0.377}}
  # A sweep from 0.5 to 8 Hz on 2500 lines.
  - name: chirp_2500lines
    card: {lines: 2500,
           profile: {type: chirp, amplitude_rad: 0.3, f0_hz: 0.5, f1_hz: 8, sweep_s: 4}}
  # A point-to-point move at 20 kHz.
  - name: trapezoid_20khz
    card:
      rate_hz: 20000
      profile: {type: trapezoid, distance_rad: 2*pi, v_max_rad_s: 8, a_max_rad_s2: 40,
                dwell_s: 0.5}
