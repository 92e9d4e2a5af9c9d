// Reads an estimator's text parameters with range checks. Configuration time only: errors
// are exceptions whose message names the key, the value and the allowed range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "edgestamp/plugin_abi.h"

namespace edgestamp {

class ParameterError : public std::runtime_error {
 public:
  explicit ParameterError(const std::string& message) : std::runtime_error(message) {}
};

class Parameters {
 public:
  Parameters(const edgestamp_param* params, std::size_t count);

  // An integer in [min, max]; `fallback` when the key is absent. `range` explains the bounds
  // when they are derived from other keys (e.g. "order + 1 .. 64").
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t min,
                       std::int64_t max, std::string_view range = {});

  // Throws for any key not read by integer() so far, listing the keys that were read.
  void reject_unknown() const;

 private:
  struct Entry {
    std::string key;
    std::string value;
    bool used = false;
  };
  Entry* find(std::string_view key);

  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

}  // namespace edgestamp
