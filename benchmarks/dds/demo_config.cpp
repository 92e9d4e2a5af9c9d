#include "edgestamp/benchmarks/demo_config.hpp"

namespace edgestamp {

std::string_view demo_config_text() {
  return R"(card:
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
)";
}

ConfigNode benchmark_config(const std::string& file, const std::vector<std::string>& overrides) {
  if (!file.empty()) return ConfigNode::load_file(file, overrides);
  return ConfigNode::with_overrides(
      ConfigNode::from_string(std::string(demo_config_text()), "<embedded demo config>"),
      overrides);
}

}  // namespace edgestamp
