#include "parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace edgestamp {

namespace {

void remember(std::vector<std::string>& known, std::string_view key) {
  if (std::find(known.begin(), known.end(), key) == known.end()) known.emplace_back(key);
}

std::string number_text(const ParameterSpec& spec, double x) {
  if (spec.kind != ParameterKind::kReal) return std::to_string(static_cast<std::int64_t>(x));
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

std::string default_text(const ParameterSpec& spec) {
  if (!spec.shown_default.empty()) return std::string(spec.shown_default);
  if (spec.kind == ParameterKind::kBoolean) return spec.fallback != 0.0 ? "true" : "false";
  return number_text(spec, spec.fallback);
}

std::string range_text(const ParameterSpec& spec) {
  if (spec.derived) return std::string(spec.note);
  // Built by append: gcc 12 warns falsely (-Wrestrict, PR105651) on "literal" + string.
  std::string range;
  if (spec.kind == ParameterKind::kBoolean) {
    range = "true|false";
  } else {
    range.append("[").append(number_text(spec, spec.min)).append(", ");
    range.append(number_text(spec, spec.max)).append("]");
  }
  if (spec.kind == ParameterKind::kIntegerOrKeyword) range.append(" or ").append(spec.keyword);
  if (!spec.note.empty()) range.append(" ").append(spec.note);
  return range;
}

}  // namespace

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
  remember(known_, key);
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
  remember(known_, key);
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
  remember(known_, key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;
  if (entry->value == "true") return true;
  if (entry->value == "false") return false;
  throw ParameterError("key '" + entry->key + "' = '" + entry->value +
                       "' is not a boolean; allowed: true, false");
}

std::string Parameters::text(std::string_view key, std::string fallback) {
  remember(known_, key);
  Entry* entry = find(key);
  if (entry == nullptr) return fallback;
  entry->used = true;
  return entry->value;
}

bool Parameters::is(std::string_view key, std::string_view value) {
  Entry* entry = find(key);
  if (entry == nullptr || entry->value != value) return false;
  remember(known_, key);
  entry->used = true;
  return true;
}

bool Parameters::given(std::string_view key) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry& entry) { return entry.key == key; });
}

void Parameters::declare(std::string_view key) { remember(known_, key); }

void Parameters::reject_unknown() const {
  for (const Entry& entry : entries_) {
    // A key read is known; a key is known before it is read only when declared.
    if (std::find(known_.begin(), known_.end(), entry.key) != known_.end()) continue;
    std::string known;
    for (const std::string& name : known_) known += (known.empty() ? "" : ", ") + name;
    throw ParameterError("unknown key '" + entry.key +
                         "'; known keys: " + (known.empty() ? std::string("none") : known));
  }
}

std::string parameter_listing(std::span<const ParameterSpec> table) {
  std::size_t key_width = 0;
  std::size_t default_width = 0;
  std::size_t range_width = 0;
  for (const ParameterSpec& spec : table) {
    key_width = std::max(key_width, spec.key.size());
    default_width = std::max(default_width, default_text(spec).size());
    range_width = std::max(range_width, range_text(spec).size());
  }
  const auto column = [](std::string& line, std::string_view text, std::size_t width) {
    line.append(text).append(width - text.size() + 2, ' ');
  };
  std::string listing;
  for (const ParameterSpec& spec : table) {
    column(listing, spec.key, key_width);
    column(listing, default_text(spec), default_width);
    column(listing, range_text(spec), range_width);
    listing.append(spec.meaning).append("\n");
  }
  return listing;
}

ParameterValues::ParameterValues(Parameters& params, std::span<const ParameterSpec> table)
    : params_(params) {
  // Unknown keys first: a misspelt key is then reported as itself, not as the rule that its
  // absence breaks (a misspelt skip: auto would otherwise be "need 'skip' = auto").
  for (const ParameterSpec& spec : table) params.declare(spec.key);
  params.reject_unknown();
  values_.reserve(table.size());
  for (const ParameterSpec& spec : table) {
    Value& value = values_.emplace_back();
    value.spec = &spec;
    value.given = params.given(spec.key);
    value.number = spec.fallback;
    if (spec.derived) continue;
    const auto read_integer = [&](std::string_view note) {
      return static_cast<double>(params.integer(spec.key, static_cast<std::int64_t>(spec.fallback),
                                                static_cast<std::int64_t>(spec.min),
                                                static_cast<std::int64_t>(spec.max), note));
    };
    switch (spec.kind) {
      case ParameterKind::kInteger:
        value.number = read_integer(spec.note);
        break;
      case ParameterKind::kIntegerOrKeyword:
        value.keyword = params.is(spec.key, spec.keyword);
        if (!value.keyword) value.number = read_integer(std::string("or ").append(spec.keyword));
        break;
      case ParameterKind::kReal:
        value.number = params.real(spec.key, spec.fallback, spec.min, spec.max, spec.note);
        break;
      case ParameterKind::kBoolean:
        value.number = params.boolean(spec.key, spec.fallback != 0.0) ? 1.0 : 0.0;
        break;
    }
  }
}

std::size_t ParameterValues::index(std::string_view key) const {
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (values_[i].spec->key == key) return i;
  }
  throw std::logic_error("key '" + std::string(key) + "' is not in the strategy's table");
}

const ParameterSpec& ParameterValues::spec(std::string_view key) const {
  return *values_[index(key)].spec;
}
bool ParameterValues::given(std::string_view key) const { return values_[index(key)].given; }
std::int64_t ParameterValues::integer(std::string_view key) const {
  return static_cast<std::int64_t>(values_[index(key)].number);
}
double ParameterValues::real(std::string_view key) const { return values_[index(key)].number; }
bool ParameterValues::boolean(std::string_view key) const {
  return values_[index(key)].number != 0.0;
}
bool ParameterValues::is_keyword(std::string_view key) const { return values_[index(key)].keyword; }

std::int64_t ParameterValues::integer_within(std::string_view key, std::int64_t min,
                                             std::int64_t max) {
  Value& value = values_[index(key)];
  const std::int64_t read = params_.integer(key, static_cast<std::int64_t>(value.spec->fallback),
                                            min, max, value.spec->note);
  value.number = static_cast<double>(read);
  return read;
}

double ParameterValues::real_within(std::string_view key, double min, double max,
                                    std::string_view note) {
  Value& value = values_[index(key)];
  value.number =
      params_.real(key, value.spec->fallback, min, max, note.empty() ? value.spec->note : note);
  return value.number;
}

}  // namespace edgestamp
