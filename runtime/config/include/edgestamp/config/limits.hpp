// Every resource limit of a configuration, in one place (docs/reliability.md, "Resource
// limits"). A configuration that would exceed one is refused when it is read, with the limit
// and what it would have cost in the message, instead of growing until the OOM killer ends
// the process. Limits of the layers below are enforced there and repeated here.
#pragma once

#include <cstddef>
#include <cstdint>

#include "edgestamp/core/csv_reader.hpp"
#include "edgestamp/sim/replay_card.hpp"

namespace edgestamp::limits {

// Names that become path components under `compare --out` (scenarios, estimators, and so
// {axis} and {estimator} in calibration_file): this many bytes as configured. Names a sweep or
// tune makes ("ts[events=8,skip=3]") may reach kMaxGeneratedNameLength: a Linux file name is
// at most 255 bytes, and a trace adds ".csv".
inline constexpr std::size_t kMaxNameLength = 64;
inline constexpr std::size_t kMaxGeneratedNameLength = 200;

// `compare` keeps every sample of every scenario in memory until it has ranked them (the
// time, the reference and each estimator's estimate: 32 + 40 bytes per estimator per
// sample), then writes the traces. All scenarios together may keep this much.
inline constexpr std::uint64_t kMaxCompareTraceBytes = std::uint64_t{2} << 30;  // 2 GiB

// Scenarios and estimators after a sweep or tune is expanded (the cartesian product is
// counted before it is built). Each scenario is a run and a folder of traces.
inline constexpr std::uint64_t kMaxScenarios = 10'000;
inline constexpr std::uint64_t kMaxEstimators = 1'000;

// Axes of one configuration (`axes: N` or the list): the bound of an EncoderEventFrame
// (idl/edgestamp_types.idl, MAX_FRAME_AXES). With `dds.samples: per_axis` every axis and
// estimator is a DDS instance of the estimates topic, at most kMaxTopicInstances of them
// (runtime/dds/src/dds_context.cpp, kMaxInstances); with per_period an EstimateFrame holds
// at most kMaxFrameEstimators estimators (MAX_FRAME_ESTIMATORS).
inline constexpr std::uint64_t kMaxAxes = 1024;
inline constexpr std::uint64_t kMaxTopicInstances = 4096;
inline constexpr std::uint64_t kMaxFrameEstimators = 16;

// The true edge positions simulated encoders keep (8 bytes per count, 4 counts per line),
// all axes of a configuration together.
inline constexpr std::uint64_t kMaxEdgeTableBytes = std::uint64_t{1} << 30;  // 1 GiB

// Files a replay card reads: rows per file (sim), bytes per line (core).
inline constexpr std::uint64_t kMaxReplayRows = edgestamp::kMaxReplayRows;
inline constexpr std::size_t kMaxCsvLineBytes = edgestamp::kMaxCsvLineBytes;

// A simulated card counts its clock in int64: duration_s * clock_hz is at most 2^62 ticks
// (runtime/sim/src/simulated_card.cpp). A live card streams: its memory does not grow with
// the duration, so no other cap applies to `edgestamp card` / `run`.

}  // namespace edgestamp::limits
