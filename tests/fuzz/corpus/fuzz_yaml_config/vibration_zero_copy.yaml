plugin: build/lib/libedgestamp_estimators.so
axes: 3
card:
  lines: 2500
  duration_s: 1
  counter_offset: 18446744073709551000
  errors: {eccentricity_arcmin: 1.5, seed: 9}
  profile: {type: vibration, amplitude_rad: 0.001, frequency_hz: 200, offset_rad: 1}
estimators:
  - {name: ts, type: time_stamping, events: 64, order: 4, skip: 1000000}
dds: {domain_id: 232, transport: intraprocess, zero_copy: true, topic_prefix: test/}
