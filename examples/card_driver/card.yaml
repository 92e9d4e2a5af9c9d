# The example driver on a card node, estimated by the built-in plugin. `driver` is relative
# to the working directory (run from the repository root after building the example into
# build-card-driver/).
card:
  type: driver
  driver: build-card-driver/libconstant_speed_card.so
  parameters: {lines: 500, velocity_rad_s: 3.0, rate_hz: 1000}
estimators:
  - {name: naive, type: naive}
  - {name: ts, type: time_stamping, order: 2, events: 5}
