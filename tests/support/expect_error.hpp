// Asserts that `make` throws edgestamp::Error with a one-line message containing each part;
// error_message() returns that message for a test to check itself.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "expect_throw.hpp"

namespace edgestamp::test {

inline void expect_error(const std::function<void()>& make, const std::vector<std::string>& parts) {
  expect_throw<Error>(make, parts);
}

// The message of the edgestamp::Error `make` throws; "" when it throws none.
inline std::string error_message(const std::function<void()>& make) {
  try {
    make();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace edgestamp::test
