// One simulated axis (a 100-line encoder on a 1 Hz sine, 3 s at 1 kHz) as the card node
// would publish it, and an AxisPipeline running naive and time stamping (sigma 3) on it:
// the set-up of the host's per-axis tests without DDS.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimator_host.hpp"

namespace edgestamp::test {

// The axis as YAML, `duration_s` seconds long (the fixture's: 3).
inline std::string pipeline_config(double duration_s = 3.0) {
  std::ostringstream text;
  text << R"(
card:
  lines: 100
  duration_s: )"
       << duration_s << R"(
  errors: {seed: 3}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
)";
  return text.str();
}

class PipelineFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    plugin_ = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
    config_ = load_runtime_config(ConfigNode::from_string(pipeline_config(), "test.yaml"));
    auto card = make_card(config_.axes[0].card);
    RawBatch raw;
    while (card->next(raw)) {
      batches_.emplace_back();
      to_message(0, raw, card->properties(), batches_.back());
      truth_.push_back(*raw.truth);
    }
    pipeline_ = std::make_unique<AxisPipeline>(0, config_.estimators, *plugin_);
  }

  std::shared_ptr<PluginLibrary> plugin_;
  RuntimeConfig config_;
  std::vector<msg::EncoderEventBatch> batches_;  // one per controller sample
  std::vector<TruthSample> truth_;               // the simulator's truth of each
  std::unique_ptr<AxisPipeline> pipeline_;
  HostStats stats_;
  std::vector<msg::Estimate> out_;
};

}  // namespace edgestamp::test
