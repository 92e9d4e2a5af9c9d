// The statistics lines the card and the host print on stderr (at exit, and every
// --stats-every seconds for the host).
#pragma once

#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/estimator_host.hpp"

namespace edgestamp {

// "card: N periods, ..." and one "card driver: ..." line per line of the driver's statistics.
void report(const CardNodeStats& s, const CardNode& card);
// "host: N batches, N estimates, ...".
void report(const HostStats& s);

}  // namespace edgestamp
