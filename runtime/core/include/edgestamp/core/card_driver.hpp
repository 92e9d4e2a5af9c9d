// Counter-card drivers (plugin/include/edgestamp/card_abi.h) as CounterCards: the one path by
// which the card node and compare read every card, a driver library's or an in-tree one.
//
// The host keeps the promises a driver cannot be trusted with: it checks the descriptor and
// every property before use, owns the event buffers, refuses a read that reports more events
// than the buffer holds, and turns a driver that has no sample in time into a stall the card
// node counts (a stalled axis is then flagged STALE by the estimator host).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/card_abi.h"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/core/plugin_loader.hpp"

namespace edgestamp {

// Caps on what a driver may report, so a broken one cannot make the host allocate without
// bound: the axes of a frame (msg::MAX_FRAME_AXES) and a megabyte-event FIFO.
inline constexpr std::uint32_t kMaxDriverAxes = 1024;
inline constexpr std::uint32_t kMaxDriverFifoDepth = 1u << 20;

// One axis of a card, as its driver describes it.
struct DriverAxisProperties {
  CardProperties card;
  std::uint32_t axis_count = 1;
  std::uint32_t flags = 0;  // EDGESTAMP_CARD_*
};

class CardDriverLibrary {
 public:
  // Loads `path` (once per file: a symlink or another spelling of the path is the same
  // library) and checks the descriptor. Throws Error with one line naming the file: missing,
  // not a shared library, no EDGESTAMP_CARD_ENTRY_POINT (an estimator plugin is named as
  // such), another card ABI, a struct size or function that differs.
  static std::shared_ptr<const CardDriverLibrary> open(const std::string& path);

  ~CardDriverLibrary();
  CardDriverLibrary(const CardDriverLibrary&) = delete;
  CardDriverLibrary& operator=(const CardDriverLibrary&) = delete;

  const std::string& path() const { return path_; }
  const edgestamp_card_descriptor& descriptor() const { return *descriptor_; }

  // What the driver says axis `axis` of a card with these parameters is, checked: register
  // widths 16/32/64, clock, rate and resolution finite and positive, 1..kMaxDriverFifoDepth
  // events, 1..kMaxDriverAxes axes, axis in range, no unknown flag. Throws Error.
  DriverAxisProperties describe(const std::vector<Parameter>& parameters, std::uint32_t axis) const;

 private:
  CardDriverLibrary(std::string path, void* handle, const edgestamp_card_descriptor* descriptor);

  std::string path_;
  void* handle_;
  const edgestamp_card_descriptor* descriptor_;
};

// How the card node reads one axis of a driver's card.
struct DriverCardOptions {
  std::uint32_t axis = 0;  // which axis of the card
  // The card paces (EDGESTAMP_CARD_PACES): each read waits for the card's own sample, at
  // most stall_timeout_s, after which next() returns false with stalled() true.
  bool paced_by_driver = false;
  double stall_timeout_s = 0.1;
  std::uint64_t max_samples = 0;  // the card ends after this many samples; 0: when it says
};

// One axis of the card the driver at `path` opens with `parameters`. The axes of one card
// (the same driver file, parameters and pacing) share one open card, read once per sample
// for all of them. Throws Error (one line) for a driver or parameters it refuses.
std::unique_ptr<CounterCard> open_driver_card(const std::string& path,
                                              const std::vector<Parameter>& parameters,
                                              const DriverCardOptions& options);

// An in-tree card (simulated, replay) run through the driver ABI like any driver library.
std::unique_ptr<CounterCard> as_driver_card(std::unique_ptr<CounterCard> card);

}  // namespace edgestamp
