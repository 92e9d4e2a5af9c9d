// Asserts that `make` throws edgestamp::Error with a one-line message containing each part;
// error_message() returns that message for a test to check itself.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "edgestamp/runtime/error.hpp"

namespace edgestamp::test {

inline void expect_error(const std::function<void()>& make, const std::vector<std::string>& parts) {
  try {
    make();
    ADD_FAILURE() << "no edgestamp::Error thrown";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
  }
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
