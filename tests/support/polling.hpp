// What the process tests share: the whole text of a file a node wrote, and polling for a
// condition another process brings about, with a bound.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include "file_text.hpp"

namespace edgestamp::test {

// "" when the file cannot be read.
inline std::string slurp(const std::string& path) { return file_text(path); }

// Polls `done` every 10 ms for up to `timeout_s`; its last answer.
inline bool wait_until(double timeout_s, const std::function<bool()>& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace edgestamp::test
