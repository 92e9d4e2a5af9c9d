// What estimators learn (an edge calibration table) lives in files the host keeps, one per
// estimator and axis: read before the axis's first update, written when the axis ends and
// only if something was learned. The plugin itself never touches a file (docs/interface.md).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/core/axis_chain.hpp"

namespace edgestamp {

// The file's text, or nothing when there is no file. Throws Error "FILE: cannot be read: ...".
std::optional<std::string> read_state_file(const std::string& path);

// Replaces `path` atomically: writes PATH.tmp, fsyncs it, renames it over PATH and fsyncs the
// directory, so a crash or SIGKILL at any moment leaves the previous file or the new one,
// whole. On failure (no directory, read-only, disk full) the previous file is untouched, the
// temporary file removed, and Error says "FILE: cannot be saved: ...".
void write_state_file(const std::string& path, const std::string& text);

// Restores estimator i of `chain` from files[i] (skipped when empty or when there is no
// file). Throws Error naming the file when it cannot be read or the estimator refuses it
// (another strategy's, another counts_per_rev, a bad line). Before the first update.
void load_learned_state(AxisChain& chain, const std::vector<std::string>& files);

// Writes estimator i's learned state to files[i] when there is a file and the estimator
// learned something since it was created or loaded. Returns the number of files written.
// Throws Error naming the first file that could not be saved (the others are still tried).
std::size_t save_learned_state(const AxisChain& chain, const std::vector<std::string>& files);

}  // namespace edgestamp
