#include "edgestamp/core/estimator_spec.hpp"

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

[[noreturn]] void bad_spec(const std::string& text, const std::string& why) {
  throw Error("--estimator '" + text + "': " + why + " (expected NAME=STRATEGY[:KEY=VALUE,...])");
}

}  // namespace

EstimatorSpec parse_estimator_spec(const std::string& text) {
  EstimatorSpec spec;
  const auto equals = text.find('=');
  const auto colon = text.find(':');
  if (equals == std::string::npos || (colon != std::string::npos && colon < equals)) {
    bad_spec(text, "no '=' after the estimator name");
  }
  spec.name = text.substr(0, equals);
  spec.strategy = text.substr(equals + 1, colon == std::string::npos ? colon : colon - equals - 1);
  if (spec.name.empty()) bad_spec(text, "empty estimator name");
  if (spec.strategy.empty()) bad_spec(text, "empty strategy");
  if (colon == std::string::npos) return spec;

  std::string rest = text.substr(colon + 1);
  std::size_t start = 0;
  while (start <= rest.size()) {
    const auto comma = rest.find(',', start);
    const std::string item = rest.substr(start, comma == std::string::npos ? comma : comma - start);
    const auto item_equals = item.find('=');
    if (item_equals == std::string::npos || item_equals == 0) {
      bad_spec(text, "parameter '" + item + "' is not KEY=VALUE");
    }
    spec.parameters.push_back({item.substr(0, item_equals), item.substr(item_equals + 1)});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return spec;
}

}  // namespace edgestamp
