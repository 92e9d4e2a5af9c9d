# Your estimator beside ours: the moving average of examples/my_estimator (its own plugin)
# ranked against time stamping and naive differencing (the built-in plugin) on the same
# simulated encoder. Build the plugin first (README.md), then:
#
#   edgestamp compare examples/my_estimator/compare.yaml
#
# `plugin:` of an estimator is relative to this file's folder; estimators without it come
# from the command's plugin (--plugin, else the one installed next to edgestamp).

warmup_s: 1.0
baseline: naive

card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 4
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 1}
  profile: {type: sine, frequency_hz: 1, amplitude_rad: pi/2}

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, events: 5, order: 2, skip: 3}
  - {name: ma8, type: moving_average, window: 8, plugin: build/libmy_estimator.so}

scenarios:
  - {name: sine_pi_2}
  - {name: sine_pi_8_5Hz, card: {profile: {amplitude_rad: pi/8, frequency_hz: 5}}}
