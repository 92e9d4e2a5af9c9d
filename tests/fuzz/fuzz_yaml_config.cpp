// Bytes as a YAML configuration -> ConfigNode::from_string -> the DDS runtime's and compare's
// loaders, then the card section of what they accept -> make_card. The contract (config_node.hpp)
// is that anything wrong is an edgestamp::Error naming the file, line and key; only that is
// caught, so any other exception escapes to libFuzzer and is a finding, as is a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"

namespace {

// A few cards per input are built; a sweep can multiply them by thousands, all alike.
constexpr std::size_t kMaxCards = 4;
// An encoder model holds one offset per edge; ten million lines (the allowed maximum) is
// 320 MB per card, which is legal but would only slow the fuzzer down.
constexpr double kMaxLines = 100'000;

// Builds the card, as `compare` and the card node do before their first sample. A replay
// card is not opened: its paths come from the input and could name any file on this
// machine (fuzz_replay_csv covers the reader).
void build_card(const edgestamp::ConfigNode& card) {
  const YAML::Node& yaml = card.yaml();
  if (!yaml.IsMap()) return;
  if (yaml["type"] && yaml["type"].IsScalar() && yaml["type"].Scalar() != "simulated") return;
  if (yaml["lines"] && yaml["lines"].IsScalar()) {
    const auto lines = edgestamp::parse_config_number(yaml["lines"].Scalar());
    if (lines && *lines > kMaxLines) return;
  }
  try {
    (void)edgestamp::make_card(card);
  } catch (const edgestamp::Error&) {
    // A refused card: the documented outcome.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The loaders dlopen what an estimator's `plugin:` or a card's `driver:` names, which the
  // input could point at any file on this machine (the loaders' checks of such files have
  // their own tests): inputs that could name one are left out.
  if (text.find("plugin") != std::string::npos || text.find("driver") != std::string::npos) {
    return 0;
  }
  try {
    const edgestamp::RuntimeConfig runtime =
        edgestamp::load_runtime_config(edgestamp::ConfigNode::from_string(text, "fuzz.yaml"));
    for (std::size_t i = 0; i < runtime.axes.size() && i < kMaxCards; ++i) {
      build_card(runtime.axes[i].card);
    }
  } catch (const edgestamp::Error&) {
  }
  try {
    const edgestamp::CompareConfig compare =
        edgestamp::load_compare_config(edgestamp::ConfigNode::from_string(text, "fuzz.yaml"));
    for (std::size_t i = 0; i < compare.scenarios.size() && i < kMaxCards; ++i) {
      build_card(compare.scenarios[i].card);
    }
  } catch (const edgestamp::Error&) {
  }
  return 0;
}
