#include "in_tree_driver.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>

namespace edgestamp {
namespace {

struct InTreeCard {
  CounterCard& card;
  RawBatch batch;  // reused: no allocation once its storage has grown
};

InTreeCard& self(edgestamp_card* card) { return *reinterpret_cast<InTreeCard*>(card); }

void write_error(char* error, std::size_t size, const char* text) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s", text);
}

int refuse_describe(const edgestamp_param*, std::size_t, std::uint32_t, edgestamp_card_properties*,
                    char* error, std::size_t error_size) {
  write_error(error, error_size, "an in-tree card is built from its configuration");
  return 1;
}

edgestamp_card* refuse_open(const edgestamp_param*, std::size_t, char* error,
                            std::size_t error_size) {
  write_error(error, error_size, "an in-tree card is built from its configuration");
  return nullptr;
}

void close(edgestamp_card* card) { delete &self(card); }

int read(edgestamp_card* card, std::uint64_t, edgestamp_card_sample* axes, std::uint32_t count,
         char* error, std::size_t error_size) {
  if (count != 1) {
    write_error(error, error_size, "an in-tree card has one axis");
    return EDGESTAMP_CARD_READ_ERROR;
  }
  InTreeCard& in = self(card);
  try {
    if (!in.card.next(in.batch)) return EDGESTAMP_CARD_READ_END;
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
    return EDGESTAMP_CARD_READ_ERROR;
  }
  const RawBatch& b = in.batch;
  edgestamp_card_sample& s = axes[0];
  s.sample_ticks = b.sample_ticks_raw;
  s.sample_count = b.sample_count_raw;
  // The count is reported as it is: more events than the card's own fifo_depth would be a
  // bug of the card, which the host's check then names.
  s.event_count = static_cast<std::uint32_t>(b.events.size());
  const std::size_t copied = std::min<std::size_t>(b.events.size(), s.event_capacity);
  for (std::size_t i = 0; i < copied; ++i) s.events[i] = {b.events[i].ticks, b.events[i].count};
  s.overflow_count = b.overflow_count;
  s.flags = b.sample_flags;
  s.card_skip = b.card_skip;
  s.has_truth = b.truth ? 1 : 0;
  if (b.truth) {
    s.truth_position_rad = b.truth->position_rad;
    s.truth_velocity_rad_s = b.truth->velocity_rad_s;
    s.truth_acceleration_rad_s2 = b.truth->acceleration_rad_s2;
  }
  return EDGESTAMP_CARD_READ_SAMPLE;
}

const edgestamp_card_descriptor kDescriptor = {
    EDGESTAMP_CARD_ABI_VERSION,
    sizeof(edgestamp_card_descriptor),
    sizeof(edgestamp_card_properties),
    sizeof(edgestamp_card_sample),
    sizeof(edgestamp_card_event),
    sizeof(edgestamp_param),
    "edgestamp in-tree cards",
    "1",
    "built from the card section of a configuration\n",
    refuse_describe,
    refuse_open,
    close,
    read,
    nullptr,
};

}  // namespace

const edgestamp_card_descriptor& in_tree_descriptor() { return kDescriptor; }

edgestamp_card* in_tree_handle(CounterCard& card) {
  return reinterpret_cast<edgestamp_card*>(new InTreeCard{card, {}});
}

}  // namespace edgestamp
