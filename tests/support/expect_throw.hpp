// Asserts that `make` throws an `Exception` with a one-line message containing each part: the
// form every located error of edgestamp takes (runtime's Error, the plugin's ParameterError).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace edgestamp::test {

template <typename Exception>
void expect_throw(const std::function<void()>& make, const std::vector<std::string>& parts) {
  try {
    make();
    ADD_FAILURE() << "nothing thrown";
  } catch (const Exception& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    }
  }
}

}  // namespace edgestamp::test
