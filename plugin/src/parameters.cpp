#include "parameters.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace edgestamp {

Parameters::Parameters(const edgestamp_param* params, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (params[i].key == nullptr || params[i].value == nullptr) {
      throw ParameterError("parameter " + std::to_string(i) + " has a null key or value");
    }
    if (find(params[i].key) != nullptr) {
      throw ParameterError("key '" + std::string(params[i].key) + "' is given twice");
    }
    entries_.push_back({params[i].key, params[i].value});
  }
}

Parameters::Entry* Parameters::find(std::string_view key) {
  for (Entry& entry : entries_) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

std::int64_t Parameters::integer(std::string_view key, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max, std::string_view range) {
  known_.emplace_back(key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;

  // Built by append: gcc 12 warns falsely (-Wrestrict, PR105651) on "literal" + string.
  std::string bounds("[");
  bounds.append(std::to_string(min)).append(", ").append(std::to_string(max)).append("]");
  if (!range.empty()) bounds.append(" (").append(range).append(")");
  std::int64_t value = 0;
  const char* first = entry->value.data();
  const char* last = first + entry->value.size();
  const auto [end, error] = std::from_chars(first, last, value);
  if (error != std::errc() || end != last) {
    throw ParameterError("key '" + entry->key + "' = '" + entry->value +
                         "' is not an integer; allowed: " + bounds);
  }
  if (value < min || value > max) {
    throw ParameterError("key '" + entry->key + "' = " + entry->value +
                         " is out of range; allowed: " + bounds);
  }
  return value;
}

double Parameters::real(std::string_view key, double fallback, double min, double max,
                        std::string_view range) {
  known_.emplace_back(key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;
  char text[96];
  std::snprintf(text, sizeof text, "[%g, %g]", min, max);
  std::string bounds(text);
  if (!range.empty()) bounds.append(" (").append(range).append(")");
  // strtod, not from_chars: libstdc++ 12's from_chars for double is locale-free too, but
  // strtod also reads "1e3" and "0x1p-3" the way YAML users write them.
  const char* first = entry->value.c_str();
  char* end = nullptr;
  const double value = std::strtod(first, &end);
  if (entry->value.empty() || end != first + entry->value.size()) {
    throw ParameterError("key '" + entry->key + "' = '" + entry->value +
                         "' is not a number; allowed: " + bounds);
  }
  if (!std::isfinite(value) || value < min || value > max) {
    throw ParameterError("key '" + entry->key + "' = " + entry->value +
                         " is out of range; allowed: " + bounds);
  }
  return value;
}

bool Parameters::boolean(std::string_view key, bool fallback) {
  known_.emplace_back(key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;
  if (entry->value == "true") return true;
  if (entry->value == "false") return false;
  throw ParameterError("key '" + entry->key + "' = '" + entry->value +
                       "' is not a boolean; allowed: true, false");
}

std::string Parameters::text(std::string_view key, std::string fallback) {
  known_.emplace_back(key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;
  return entry->value;
}

bool Parameters::is(std::string_view key, std::string_view value) {
  Entry* entry = find(key);
  if (entry == nullptr || entry->value != value) return false;
  known_.emplace_back(key);
  entry->used = true;
  return true;
}

void Parameters::reject_unknown() const {
  for (const Entry& entry : entries_) {
    if (entry.used) continue;
    std::string known;
    for (const std::string& name : known_) known += (known.empty() ? "" : ", ") + name;
    throw ParameterError("unknown key '" + entry.key +
                         "'; known keys: " + (known.empty() ? std::string("none") : known));
  }
}

}  // namespace edgestamp
