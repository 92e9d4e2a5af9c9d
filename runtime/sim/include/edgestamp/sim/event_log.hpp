// Recording a card's events in the replay format, so any run (simulated here, or a real
// card's driver) can be played back with `card.type: replay` and compared bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/sim/replay_card.hpp"

namespace edgestamp {

struct RecordedLog {
  ReplaySettings replay;  // settings that play the log back as the same card
  std::uint64_t events = 0;
};

// Runs `card` to its end, writing every event to `events_path` (`ticks,count`) and, when the
// card knows the truth and `truth_path` is not empty, the truth CSV. Throws Error for a card
// that drops events (FIFO overflow) or delivers register files: neither is an event log.
RecordedLog record_event_log(CounterCard& card, const std::string& events_path,
                             const std::string& truth_path);

}  // namespace edgestamp
