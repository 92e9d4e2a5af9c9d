// What `edgestamp latency` and `edgestamp scale` run when given no configuration: the card
// and estimators of examples/demo.yaml, without its dds section (each benchmark sets domain
// and transport itself). Embedded, so that an installed binary needs no source tree.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "edgestamp/config/config_node.hpp"

namespace edgestamp {

// The embedded text: examples/demo.yaml's `card:` and `estimators:` sections, line for line
// (tests/benchmarks checks that the example still contains it).
std::string_view demo_config_text();

// `file`, or the embedded demo config when `file` is empty, with the command line's --set
// `overrides` applied (ConfigNode::with_overrides).
ConfigNode benchmark_config(const std::string& file,
                            const std::vector<std::string>& overrides = {});

}  // namespace edgestamp
