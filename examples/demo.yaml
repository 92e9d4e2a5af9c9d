# One axis at 1 kHz over DDS: naive differencing against time stamping without and with skip.
#
#   ./build/bin/edgestamp run examples/demo.yaml --seconds 5 --monitor      # one process
#   ./build/bin/edgestamp card examples/demo.yaml &                         # or three:
#   ./build/bin/edgestamp host examples/demo.yaml &
#   ./build/bin/edgestamp echo examples/demo.yaml --estimator ts_skip3

card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 3600
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 1}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts_skip0, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts_skip3, type: time_stamping, events: 5, order: 2, skip: 3}

dds:
  domain_id: 42
  transport: shm          # shm | udp | intraprocess | xml (with profiles_file)
  topic_prefix: edgestamp/
  events:    {reliability: reliable, depth: 16, deadline_periods: 0, lease_s: 0.5}
  estimates: {reliability: reliable, depth: 16, deadline_periods: 0, lease_s: 0.5}
  stale_after_periods: 2  # host: republish a silent card's axes flagged STALE (0: never)
