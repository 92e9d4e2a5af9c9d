card:
  lines: 500
  clock_hz: 50e61
  rate_hz: 2000
  counter_bits: 16
  timestamp_bits: 32
  fifo_depth: 8
  hardware_skip: {skip: 2, registers: 5}
  profile: {type: trapezoid, distance_rad: 2*pi, v_max_rad_s: 30, a_max_rad_s2: 500, dwell_s: 0.1}
axes:
  - {id: 0}
  - {id: 7, card: {profile: {type: chirp, amplitude_rad: 0.1,‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹ f0_hz: 1, f1_hz: 50, sweep_s: 2}}}
estimators:
  - {name: ts, type: time_stamping, events: 8, order: 3, skip: 1}
dds:
  transport: udp
  interfaces: [127.0.0.1]
  peers: [127.0.0.1, 10.0.0.2]
  samples: per_period
  events: {reliability: best_effort, depth: 4, deadline_periods: 3, lease_s: 1}
