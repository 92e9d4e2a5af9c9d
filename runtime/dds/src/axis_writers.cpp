// The host's check that each axis has one card: two card nodes configured with the same axis
// id both publish it, and the host can only count the second one's batches as duplicates or
// out of order. That is a deployment mistake to name, not a data fault to hide in a count.
#include <algorithm>
#include <cstdio>
#include <string>

#include "edgestamp/dds/axis_pipeline.hpp"

namespace edgestamp {

namespace {

// A publication handle as Fast DDS prints a GUID: the participant prefix, then the entity.
std::string writer_name(const std::array<std::uint8_t, 16>& handle) {
  char text[64];
  int at = 0;
  for (std::size_t i = 0; i < handle.size(); ++i) {
    const char* separator = i == 0 ? "" : i == 12 ? "|" : ".";
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at), "%s%02x", separator,
                        handle[i]);
  }
  return text;
}

}  // namespace

bool note_writer(std::uint32_t axis, const std::uint8_t* writer, long long now_ns,
                 AxisWriters& writers) {
  if (std::equal(writers.last.begin(), writers.last.end(), writer)) {
    writers.last_ns = now_ns;
    return false;
  }
  // Back to the writer before the last one while both are recent: they alternate.
  const bool alternating = writers.before_ns != 0 &&
                           std::equal(writers.before.begin(), writers.before.end(), writer) &&
                           now_ns - writers.before_ns <= kTwoCardsWindowNs &&
                           now_ns - writers.last_ns <= kTwoCardsWindowNs;
  const std::array<std::uint8_t, 16> other = writers.last;
  writers.before = writers.last;
  writers.before_ns = writers.last_ns;
  std::copy(writer, writer + writers.last.size(), writers.last.begin());
  writers.last_ns = now_ns;
  if (!alternating || writers.warned) return false;
  writers.warned = true;
  std::fprintf(stderr,
               "edgestamp: warning: axis %u is published by two cards (writer %s and %s); "
               "their batches are counted as out of order\n",
               axis, writer_name(other).c_str(), writer_name(writers.last).c_str());
  return true;
}

}  // namespace edgestamp
