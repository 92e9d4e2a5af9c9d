// Reads an estimator's text parameters with range checks. Configuration time only: errors
// are exceptions whose message names the key, the value and the allowed range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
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

  bool given(std::string_view key) const;

  // A key that is valid though not read yet: reject_unknown() neither refuses nor omits it.
  void declare(std::string_view key);

  // Throws for any key neither read so far nor declared, listing the keys that are.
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

enum class ParameterKind {
  kInteger,
  kReal,
  kBoolean,
  kIntegerOrKeyword,  // an integer, or the word `keyword` (skip: auto)
};

// One key of a strategy. A strategy's table of these is what `edgestamp plugins` lists, what
// create accepts and checks, and what an absent key means.
struct ParameterSpec {
  std::string_view key;
  ParameterKind kind = ParameterKind::kInteger;
  // When the key is absent: the number, or 0 / 1 for a boolean. Text keys default to "".
  double fallback = 0.0;
  // Inclusive bounds of a number. For a `derived` key they are the widest that any values
  // of the other keys allow, so a value outside is always refused.
  double min = 0.0;
  double max = 0.0;
  // What else restricts the value ("odd"), shown after the bounds in the listing and in the
  // error message. For a derived key it is the listed range itself ("order + 1 .. 64").
  std::string_view note = {};
  // The bounds depend on other keys: the strategy's code reads the key with them
  // (ParameterValues::integer_within, real_within).
  bool derived = false;
  std::string_view keyword = {};        // kIntegerOrKeyword: the word allowed besides integers
  std::string_view shown_default = {};  // listed instead of `fallback`: "2pi/rad_per_count"
  std::string_view meaning = {};
};

// The `parameters` text of edgestamp_strategy_info: one aligned line per key,
// "key  default  range  meaning".
std::string parameter_listing(std::span<const ParameterSpec> table);

// A strategy's parameters read through its table. Construction refuses keys not in the table,
// then reads and checks every key that is not derived, in table order; what stays to the
// strategy's code is the derived keys and the rules that tie keys together.
class ParameterValues {
 public:
  ParameterValues(Parameters& params, std::span<const ParameterSpec> table);

  const ParameterSpec& spec(std::string_view key) const;
  bool given(std::string_view key) const;
  // The value read, or the table's default for an absent key.
  std::int64_t integer(std::string_view key) const;
  double real(std::string_view key) const;
  bool boolean(std::string_view key) const;
  bool is_keyword(std::string_view key) const;  // a kIntegerOrKeyword key given as its word

  // A derived key, read now and checked against the bounds its note describes, evaluated by
  // the caller; the table's default when absent. `note` replaces the table's in the message.
  std::int64_t integer_within(std::string_view key, std::int64_t min, std::int64_t max);
  double real_within(std::string_view key, double min, double max, std::string_view note);

 private:
  struct Value {
    const ParameterSpec* spec = nullptr;
    bool given = false;
    bool keyword = false;
    double number = 0.0;  // every integer the tables allow is exact in a double
  };
  std::size_t index(std::string_view key) const;  // throws std::logic_error if not in the table

  Parameters& params_;
  std::vector<Value> values_;
};

}  // namespace edgestamp
