// SIGINT and SIGTERM ask a node to stop; it then deletes its DDS entities and exits 0.
#pragma once

#include <atomic>

namespace edgestamp {

// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& stop_requested();

// Sleeps until a stop is requested or `seconds` have passed (seconds <= 0: forever).
void wait_for_stop(double seconds);

}  // namespace edgestamp
