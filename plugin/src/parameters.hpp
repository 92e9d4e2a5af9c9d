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

  // A finite real in [min, max] ("1e3", "0.5"); `fallback` when the key is absent.
  double real(std::string_view key, double fallback, double min, double max,
              std::string_view range = {});

  // true / false; `fallback` when the key is absent.
  bool boolean(std::string_view key, bool fallback);

  // The text as given (a file name, a keyword); `fallback` when the key is absent.
  std::string text(std::string_view key, std::string fallback);

  // True when the key is present with exactly this text (e.g. skip: auto); marks it read
  // only then, so that the caller can read the key otherwise with integer().
  bool is(std::string_view key, std::string_view value);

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
