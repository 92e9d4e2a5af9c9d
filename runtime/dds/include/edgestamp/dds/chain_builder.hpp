// Builds axis chains off the real-time path. Creating estimators allocates, may load a
// calibration table from disk and may take milliseconds; destroying them frees memory. The
// host's listener thread does neither: it asks for a chain, goes on holding the axis's last
// estimates (flagged STARTING), and picks the chain up from a later batch once it is built.
// Old chains are handed back here to be destroyed.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "edgestamp/core/axis_chain.hpp"

namespace edgestamp {

class ChainBuilder {
 public:
  // What a request yields: the chain, or the one-line reason it could not be built.
  class Pending {
   public:
    // Without blocking (a try_lock): true once the build is done, successful or not.
    bool ready() noexcept;
    // After ready(): the chain (null when the build failed; why() says why).
    std::unique_ptr<AxisChain> take() noexcept;
    bool failed() const noexcept { return failed_; }

   private:
    friend class ChainBuilder;
    std::mutex mutex_;
    bool done_ = false;
    bool failed_ = false;
    std::unique_ptr<AxisChain> chain_;
  };

  ChainBuilder();
  ~ChainBuilder();  // finishes the queued builds and disposals, then joins
  ChainBuilder(const ChainBuilder&) = delete;
  ChainBuilder& operator=(const ChainBuilder&) = delete;

  // Queues `build` (which may throw Error: the build then fails). Allocates: call it where a
  // rare allocation is acceptable (a card appearing or changing), never per batch.
  std::shared_ptr<Pending> request(std::function<std::unique_ptr<AxisChain>()> build);

  // Destroys `chain` on the builder's thread.
  void dispose(std::unique_ptr<AxisChain> chain);

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> work_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace edgestamp
