reference: paper
warmup_s: 0
card:
  type: replay
  events: recorded/events.cs
  fifo_depth: 16
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping}
sweep:
  card.fifo_depthestimators.ts.skip: [4, 64]
  estimators.ts.events: [3, 5]
