# The example driver on a card node, estimated by the built-in plugin. `driver` is relative
# to this file's folder, like every path of a configuration: here the example built into
# build-card-driver/ at the repository's root. Runs from any directory.
card:
  type: driver
  driver: ../../build-card-driver/libconstant_speed_card.so
  parameters: {lines: 500, velocity_rad_s: 3.0, rate_hz: 1000}
estimators:
  - {name: naive, type: naive}
  - {name: ts, type: time_stamping, order: 2, events: 5}
