// The in-tree cards (simulated, replay) as drivers of card_abi.h: their samples reach the
// card node and compare through the same descriptor calls and checks as a driver library's.
// They are built from their structured YAML by the config layer, so describe() and open()
// refuse: a handle comes from in_tree_handle().
#pragma once

#include "edgestamp/card_abi.h"
#include "edgestamp/core/counter_card.hpp"

namespace edgestamp {

const edgestamp_card_descriptor& in_tree_descriptor();

// A handle the descriptor reads `card` through; close() frees the handle, not the card, which
// must outlive it.
edgestamp_card* in_tree_handle(CounterCard& card);

}  // namespace edgestamp
