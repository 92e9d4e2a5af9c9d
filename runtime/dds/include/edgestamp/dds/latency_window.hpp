// The latency samples of one monitor row since its last window, bounded: a subscriber that
// never takes a window (`edgestamp echo`) must not grow without limit (it did: 20-40 MB per
// run). Past the capacity the newest samples overwrite the oldest, so the percentiles are
// those of the window's newest `capacity` samples.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgestamp/core/percentile.hpp"

namespace edgestamp {

class LatencyWindow {
 public:
  // 2^13 per (axis, estimator): a 1 s window at up to 8 kHz whole, the newest 0.4 s at 20 kHz;
  // 3 MiB for 16 axes x 3 estimators (2^16 let `edgestamp echo` grow by 14 MiB in a soak).
  static constexpr std::size_t kCapacity = 8192;

  explicit LatencyWindow(std::size_t capacity = kCapacity) : capacity_(capacity) {}

  void add(double value_us) {
    if (values_.size() < capacity_) {
      values_.push_back(value_us);
    } else {
      values_[next_] = value_us;
    }
    next_ = (next_ + 1) % capacity_;
    ++seen_;
  }

  // The p-percentile of the kept samples (edgestamp/core/percentile.hpp: nearest rank, as
  // `edgestamp latency` reports); 0 when there are none, which the monitor's table shows for
  // a row that was quiet this window. Reorders them, after which the ring no longer knows
  // its oldest sample: the monitor clears the window right after.
  double percentile(double p) { return values_.empty() ? 0.0 : edgestamp::percentile(values_, p); }

  void clear() {
    values_.clear();
    next_ = 0;
    seen_ = 0;
  }

  std::size_t size() const { return values_.size(); }
  std::uint64_t seen() const { return seen_; }  // added since the last clear, kept or not

 private:
  std::size_t capacity_;
  std::vector<double> values_;
  std::size_t next_ = 0;
  std::uint64_t seen_ = 0;
};

}  // namespace edgestamp
