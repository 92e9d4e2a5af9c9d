reference: paper
warmup_s: 0
card:
  type: replay
  events: recorded/events.csv
  truth: recorded/truth.csv
  clock_hz: 20e6
  rate_hz: 1000
  counts_per_rev: 400
  counter_bits: 32
  timestamp_bits: 16
  first_sample_ticks: 100
  initial_count: 4294967295
  initial_position_rad: -pi/4
  samples: 0
  fifo_depth: 16
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping}
sweep:
  card.fifo_depth: [4, 64]
  estimators.ts.events: [3, 5]
