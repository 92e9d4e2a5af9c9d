#include "edgestamp/dds/chain_builder.hpp"

#include <utility>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

bool ChainBuilder::Pending::ready() noexcept {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  return lock.owns_lock() && done_;
}

std::unique_ptr<AxisChain> ChainBuilder::Pending::take() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::move(chain_);
}

ChainBuilder::ChainBuilder() : thread_([this] { run(); }) {}

ChainBuilder::~ChainBuilder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::shared_ptr<ChainBuilder::Pending> ChainBuilder::request(
    std::function<std::unique_ptr<AxisChain>()> build) {
  auto pending = std::make_shared<Pending>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    work_.emplace_back([pending, build = std::move(build)] {
      std::unique_ptr<AxisChain> chain;
      bool failed = false;
      try {
        chain = build();
        failed = chain == nullptr;
      } catch (const std::exception&) {
        failed = true;  // the pipeline refuses the card's batches, as a plugin refusal
      }
      std::lock_guard<std::mutex> done(pending->mutex_);
      pending->chain_ = std::move(chain);
      pending->failed_ = failed;
      pending->done_ = true;
    });
  }
  wake_.notify_one();
  return pending;
}

void ChainBuilder::dispose(std::unique_ptr<AxisChain> chain) {
  if (!chain) return;
  // The closure owns the chain; std::function needs a copyable callable, hence shared_ptr.
  auto owned = std::shared_ptr<AxisChain>(std::move(chain));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    work_.emplace_back([owned]() mutable { owned.reset(); });
  }
  wake_.notify_one();
}

void ChainBuilder::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !work_.empty(); });
    if (work_.empty()) return;  // stopping, and everything queued is done
    std::function<void()> job = std::move(work_.front());
    work_.pop_front();
    lock.unlock();
    job();
    job = nullptr;  // a disposal's chain is destroyed here, outside the lock
    lock.lock();
  }
}

}  // namespace edgestamp
