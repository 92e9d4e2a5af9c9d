// The paper's quantized baseline: the counter sampled at the controller rate, differenced.
#pragma once

#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

class NaiveDifferenceEstimator final : public Estimator {
 public:
  explicit NaiveDifferenceEstimator(const Axis& axis);

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;

 private:
  bool counter_agrees_with_events(const Sample& sample) const noexcept;

  Axis axis_;
  std::uint32_t samples_seen_ = 0;  // saturates at 2: enough history for a second difference
  std::int64_t previous_ticks_ = 0;
  std::int64_t previous_count_ = 0;   // c[k-1]
  std::int64_t previous2_count_ = 0;  // c[k-2]
  Estimate last_estimate_{};
};

}  // namespace edgestamp
