// The paper's experiment (examples/paper_experiment.yaml) must show what the paper shows:
// at A = pi/2, skip 3 improves velocity by >= 40 % and acceleration by >= 80 % over skip 0
// (the paper measured 54 % and 92 %), time stamping beats differencing by >= 10x in
// velocity, and the best skip grows (never shrinks) with the amplitude.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"

namespace edgestamp {
namespace {

class PaperExperiment : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
    config_ = new CompareConfig(load_compare_config(ConfigNode::load_file(
        std::string(EDGESTAMP_SOURCE_DIR) + "/examples/paper_experiment.yaml")));
    runs_ = new std::vector<ScenarioRun>();
    for (const ScenarioEntry& s : config_->scenarios)
      runs_->push_back(run_scenario(s, *config_, *plugin));
  }
  static void TearDownTestSuite() {
    delete runs_;
    delete config_;
  }

  static const ScenarioRun& scenario(const std::string& name) {
    for (const ScenarioRun& r : *runs_) {
      if (r.name == name) return r;
    }
    throw std::runtime_error("no scenario " + name);
  }
  static const ErrorMetrics& metrics(const std::string& scenario_name, const std::string& name) {
    for (const EstimatorRun& e : scenario(scenario_name).estimators) {
      if (e.name == name) return e.metrics;
    }
    throw std::runtime_error("no estimator " + name);
  }

  static CompareConfig* config_;
  static std::vector<ScenarioRun>* runs_;
};

CompareConfig* PaperExperiment::config_ = nullptr;
std::vector<ScenarioRun>* PaperExperiment::runs_ = nullptr;

TEST_F(PaperExperiment, SkipThreeBeatsSkipZeroAtHalfPi) {
  const ErrorMetrics& skip0 = metrics("A_pi_2", "ts[skip=0]");
  const ErrorMetrics& skip3 = metrics("A_pi_2", "ts[skip=3]");
  EXPECT_LE(skip3.rms[1], 0.60 * skip0.rms[1]) << "velocity: at least 40 % better";
  EXPECT_LE(skip3.rms[2], 0.20 * skip0.rms[2]) << "acceleration: at least 80 % better";
}

TEST_F(PaperExperiment, TimeStampingIsTenTimesBetterThanDifferencing) {
  EXPECT_LE(10.0 * metrics("A_pi_2", "ts[skip=3]").rms[1], metrics("A_pi_2", "naive").rms[1]);
}

TEST_F(PaperExperiment, BestSkipDoesNotShrinkWithAmplitude) {
  const std::vector<std::string> amplitudes = {"A_pi_16", "A_pi_4", "A_pi_2", "A_pi"};
  const std::vector<int> skips = {0, 1, 2, 3, 4, 5, 10, 20};
  int previous_best = -1;
  for (const std::string& a : amplitudes) {
    int best = skips.front();
    for (int skip : skips) {
      const std::string name = "ts[skip=" + std::to_string(skip) + "]";
      if (metrics(a, name).rms[1] < metrics(a, "ts[skip=" + std::to_string(best) + "]").rms[1]) {
        best = skip;
      }
    }
    EXPECT_GE(best, previous_best) << a;
    previous_best = best;
  }
  EXPECT_GT(previous_best, 0) << "at A = pi some skip must pay off";
}

TEST_F(PaperExperiment, EveryEstimateIsFiniteAndValidAfterWarmUp) {
  for (const ScenarioRun& run : *runs_) {
    for (const EstimatorRun& e : run.estimators) {
      for (std::size_t k = 0; k < e.estimates.size(); ++k) {
        if (run.t_s[k] < config_->warmup_s) continue;
        ASSERT_TRUE(e.estimates[k].status & status::kValid)
            << run.name << " " << e.name << " " << k;
      }
    }
  }
}

}  // namespace
}  // namespace edgestamp
