// A stand-in for a learning estimator, for the learned-state tests: its state is whatever it
// was last given or taught, and it refuses a text that is not "table ..." (as the plugin
// refuses a foreign one), with a line number when the text asks for one ("table bad").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "edgestamp/core/axis_chain.hpp"

namespace edgestamp::test {

class Learner final : public Estimator {
 public:
  void reset() noexcept override {}
  Estimate update(const Sample&) noexcept override { return {}; }
  std::string learned_state() const override { return learned_; }
  std::string restore_state(const std::string& state) override {
    if (state.rfind("table bad", 0) == 0) return "line 2: a bad edge";
    if (state.rfind("table ", 0) != 0) return "not a table";
    restored_ = state;
    return {};
  }
  std::string learned_;
  std::string restored_;
};

inline AxisChain chain_of(std::vector<Learner*>& learners, std::size_t n) {
  std::vector<std::unique_ptr<Estimator>> estimators;
  for (std::size_t i = 0; i < n; ++i) {
    auto learner = std::make_unique<Learner>();
    learners.push_back(learner.get());
    estimators.push_back(std::move(learner));
  }
  return AxisChain(CardProperties{}, std::move(estimators));
}

}  // namespace edgestamp::test
