// What estimators learn (an edge calibration table) lives in files the host keeps, one per
// estimator and axis: read before the axis's first update, written when the axis ends and
// only if something was learned. The plugin itself never touches a file (docs/interface.md).
//
// A table is only right for the encoder it was learned on, and the plugin can check no more
// than its counts_per_rev. So the host wraps the plugin's text in an envelope of its own: which
// axis, estimator and strategy wrote it, the counts_per_rev, a fingerprint of the encoder (what
// identifies the disc and its capture to the host) and a checksum of the whole file. On load
// every field must match, else the file is refused (one line naming it, the line and both
// values) and kept as it is:
//
//   # edgestamp learned state 1
//   # axis 0
//   # estimator ts0_cal
//   # strategy time_stamping
//   # counts_per_rev 400
//   # encoder 3f2a09c4d1e2b5f6 type=simulated lines=100 clock_hz=20000000 ... errors.seed=1
//   # checksum fnv1a64 0123456789abcdef
//   edgestamp-edge-calibration 1          (the plugin's text, unchanged)
//   ...
//
// The envelope lines are comments to the plugin's format and to scripts/plot_suite.py.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/core/axis_chain.hpp"

namespace edgestamp {

// Whose learned state a file holds.
struct LearnedStateOwner {
  std::string axis;       // the axis id, or in `compare` the scenario's name
  std::string estimator;  // the estimator's name
  std::string strategy;   // its type
  double counts_per_rev = 0.0;
  // What identifies the encoder to the host, as "key=value" words separated by spaces (see
  // encoder_identity() of the config layer, describe_card() below); the file holds it and its
  // fingerprint, so a refusal can say which key changed.
  std::string encoder;
};

struct LearnedStateFile {
  std::string path;  // empty: this estimator keeps no file
  LearnedStateOwner owner;
};

// FNV-1a 64 of `text`, as 16 lowercase hex digits.
std::string fnv1a64_hex(const std::string& text);

// The fingerprint the file's `encoder` line holds for `encoder` (a LearnedStateOwner's).
inline std::string encoder_fingerprint(const std::string& encoder) { return fnv1a64_hex(encoder); }

// The identity of a card known only by what its batches say (an axis the configuration does
// not describe): "source=batches counts_per_rev=... clock_hz=... counter_bits=...
// timestamp_bits=...".
std::string describe_card(const CardProperties& card);

// `value` with every byte that would split a word or a line (space, control characters, '=',
// '%') written as %XX: names and paths stay one word of one line.
std::string escaped_word(const std::string& value);

// The file's text for `body` (the plugin's learned state) learned by `owner`.
std::string wrap_learned_state(const LearnedStateOwner& owner, const std::string& body);

// The plugin's text of a file `text` read from `path`, after checking the envelope against
// `owner`. Throws Error "PATH: line N: ..." naming what does not match, with both values.
std::string unwrap_learned_state(const std::string& path, const LearnedStateOwner& owner,
                                 const std::string& text);

// The file's text, or nothing when there is no file. Anything but a regular file (a
// directory, a FIFO, a device) is refused before it is opened, so nothing blocks; a file of
// more than `max_bytes` is refused unread. Throws Error "FILE: cannot be read: ...".
std::optional<std::string> read_state_file(const std::string& path,
                                           std::uint64_t max_bytes = UINT64_MAX);

// Replaces `path` atomically: writes PATH.tmp, fsyncs it, renames it over PATH and fsyncs the
// directory, so a crash or SIGKILL at any moment leaves the previous file or the new one,
// whole. On failure (no directory, read-only, disk full) the previous file is untouched, the
// temporary file removed, and Error says "FILE: cannot be saved: ...".
void write_state_file(const std::string& path, const std::string& text);

// Restores estimator i of `chain` from files[i] (skipped when its path is empty or there is no
// file). Throws Error naming the file when it cannot be read, its envelope is not files[i]'s
// owner's (another axis, estimator, strategy, counts_per_rev or encoder; edited; of an older
// format) or the estimator refuses it. Before the first update.
void load_learned_state(AxisChain& chain, const std::vector<LearnedStateFile>& files);

// Writes estimator i's learned state to files[i], in files[i].owner's envelope, when there is
// a file and the estimator learned something since it was created or loaded. Returns the
// number of files written. Throws Error naming the first file that could not be saved (the
// others are still tried).
std::size_t save_learned_state(const AxisChain& chain, const std::vector<LearnedStateFile>& files);

}  // namespace edgestamp
