// `edgestamp record`: what a live card publishes, written as replay logs (`ticks,count`, the
// format of runtime/sim/include/edgestamp/sim/replay_card.hpp), per-axis truth CSVs and a
// ready-to-run `compare` configuration, so that `compare DIR/replay.yaml` runs the host's
// estimators on exactly the batches the host saw (docs/runtime.md, "Recording").
//
// A recording is a list of segments per axis: a segment is a run of batches the replay can
// reproduce as one card (consecutive sequence numbers, sample instants one period apart, the
// same card properties). A missing sequence number (a gap), a batch the replay format cannot
// hold (a register file, a refused batch) or a changed card ends the segment; the next batch
// starts a new one, a scenario of its own; a card that restarts (sequence 0 again) starts a
// new run. Gaps are counted, listed and reported, never skipped silently.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/wire_batch.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct RecordOptions {
  std::string out_dir;              // absolute; exists and is empty (prepare_recording_dir)
  std::vector<std::uint32_t> axes;  // only these; empty: every axis seen
  std::string source_config;        // absolute path of the configuration recorded with
  YAML::Node source;                // its YAML: the estimators are copied from it
  std::string plugin;               // the plugin the host runs (absolute), or empty
  std::string layout = "per_axis";  // dds.samples
};

// Refuses (Error, exit 2) an --out that exists and is not an empty directory, or that cannot
// be created or written; creates it otherwise. Returns its absolute path.
std::string prepare_recording_dir(const std::string& out);

// A gap: the sequence numbers first..last of an axis that never arrived.
struct RecordedGap {
  std::uint64_t first = 0;
  std::uint64_t last = 0;
};

// One segment of an axis: a scenario of the replay.
struct RecordedSegment {
  std::string scenario;  // axis<N>, or axis<N>_from<SEQ> after a gap
  std::uint64_t first_sequence = 0;
  std::uint64_t samples = 0;          // batches in it (consecutive sequence numbers)
  std::uint64_t events = 0;           // rows of its events file
  std::uint64_t truth_rows = 0;       // rows of its truth file, in order from its first sample
  bool truth_closed = false;          // a restarted card: this segment takes no more truth
  std::uint64_t run = 1;              // the card's run (a restarted card starts run 2, ...)
  std::uint64_t flushed_samples = 0;  // samples whose rows are on disk
  std::uint64_t flushed_truth = 0;
  CardProperties card;  // as the batches carried it
  std::uint64_t first_sample_ticks = 0;
  std::uint64_t initial_count = 0;
  // The card's FIFO depth as its overflowing batches showed it (0: none overflowed), the
  // replay's card.fifo_depth, and the stand-in rows written for the events it lost.
  std::uint64_t fifo_depth = 0;
  std::uint64_t stand_in_rows = 0;
  std::string events_file, truth_file;  // relative to the recording's directory
  // The replay's view of its events: the newest event's register and its time since the
  // first sample, unwrapped row by row as ReplayCard does.
  bool has_event = false;
  std::uint64_t last_event_ticks = 0;
  std::int64_t event_offset = 0;
};

struct RecordedAxis {
  std::uint32_t id = 0;
  std::uint64_t batches = 0;      // recorded (in a segment)
  std::uint64_t events = 0;       // recorded
  std::uint64_t missing = 0;      // sequence numbers never received (in gaps)
  std::vector<RecordedGap> gaps;  // every gap; listed up to kMaxListedGaps in the metadata
  std::uint64_t gap_count = 0;
  std::uint64_t repeated = 0;          // a sequence number at or below the newest: not recorded
  std::uint64_t refused = 0;           // batches the replay format cannot hold: not recorded
  std::uint64_t register_files = 0;    // of those, hardware-skip register files
  std::uint64_t card_changes = 0;      // a new segment for changed card properties or timing
  std::uint64_t not_recorded = 0;      // batches past kMaxSegments segments
  std::uint64_t overflow_batches = 0;  // batches whose FIFO overflowed (overflow_count > 0)
  std::uint64_t events_lost = 0;       // their overflow_count, summed
  std::uint64_t overflow_not_replayed = 0;  // of those, batches the replay does not reproduce
  std::uint64_t fifo_depth = 0;             // as the first overflowing batch showed it
  std::uint64_t count_mismatches = 0;       // sample_count not the count of its last event
  std::uint64_t misbinned_events = 0;  // events whose time stamp a replay puts in another sample
  std::uint64_t truth_seen = 0;        // ground-truth samples received
  std::vector<RecordedSegment> segments;
  std::uint64_t first_sequence = 0;
  std::uint64_t last_sequence = 0;
  bool started = false;
  bool open = false;       // the newest segment takes the next batch if it continues it
  std::uint64_t runs = 1;  // runs of the card: one more each time it restarts from 0
  // The counter since the first batch, unwrapped step by step (positions of later segments).
  std::int64_t displacement = 0;
  std::uint64_t last_count = 0;
  double first_position_rad = 0.0;
  double rad_per_count = 0.0;
};

inline constexpr std::size_t kMaxListedGaps = 100;
// Segments (scenarios) per axis: the batches after the last one are counted, not recorded.
inline constexpr std::size_t kMaxSegments = 1000;

// The files of a recording, fed batch by batch; no DDS in here (tested directly). Not
// thread-safe: Recorder serialises the calls.
class RecordingWriter {
 public:
  explicit RecordingWriter(RecordOptions options);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // False when the axis is not recorded (--axes).
  bool wanted(std::uint32_t axis) const;
  void add_batch(const WireBatch& batch);
  void add_truth(std::uint32_t axis, std::uint64_t sequence, const TruthSample& truth);
  // Writes what is buffered (whole samples), then replay.yaml and recording.yaml (atomically,
  // by rename), so that a recorder killed at any moment leaves a usable recording up to the
  // last flush. Throws Error naming the file when a write fails (the file is cut back to its
  // last whole sample).
  void flush(bool complete);

  const std::map<std::uint32_t, RecordedAxis>& axes() const { return axes_; }
  std::uint64_t truth_ignored() const { return truth_ignored_; }
  double elapsed_s() const;

 private:
  struct OpenFile;
  RecordedAxis& axis(std::uint32_t id);
  void start_segment(RecordedAxis& axis, const WireBatch& batch);
  bool continues(const RecordedAxis& axis, const WireBatch& batch) const;
  void write_truth_in_order(RecordedAxis& axis);
  void write_metadata(bool complete);
  OpenFile& file(const std::string& relative);

  RecordOptions options_;
  std::map<std::uint32_t, RecordedAxis> axes_;
  // Truth that arrived before its batch, per axis and sequence number (bounded).
  std::map<std::uint32_t, std::map<std::uint64_t, TruthSample>> pending_truth_;
  std::map<std::string, std::unique_ptr<OpenFile>> files_;
  std::uint64_t truth_ignored_ = 0;
  std::string started_utc_;
  long long started_ns_ = 0;
};

// The DDS side: readers of the events and ground-truth topics (both layouts) that feed a
// RecordingWriter. The listener threads only append to its buffers; flush() writes them.
class Recorder final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Recorder(const RuntimeConfig& config, DdsContext& dds, RecordOptions options);
  ~Recorder() override;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  // Flushes the files; an Error of a write (or of a file the listener could not create) is
  // kept and rethrown by every later call.
  void flush(bool complete);
  bool failed() const;
  // Waits up to `timeout_s` for `count` matched writers of the events topic.
  bool wait_for_writers(int count, double timeout_s) const;
  // Waits up to `timeout_s` until no segment's truth lags its batches (the truth topic is
  // another reader: its last samples may arrive a moment after the batches').
  void wait_for_truth(double timeout_s);
  std::map<std::uint32_t, RecordedAxis> axes() const;

 private:
  void take_batches(eprosima::fastdds::dds::DataReader* reader);
  void take_frames(eprosima::fastdds::dds::DataReader* reader);
  void take_truth(eprosima::fastdds::dds::DataReader* reader);
  void take_truth_frames(eprosima::fastdds::dds::DataReader* reader);

  bool per_period_ = false;
  mutable std::mutex mutex_;
  RecordingWriter writer_;
  std::string failure_;           // the first error; nothing is recorded after it
  msg::EncoderEventFrame frame_;  // reused: a frame is large
  msg::GroundTruthFrame truth_frame_;
  eprosima::fastdds::dds::DataReader* events_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
};

}  // namespace edgestamp
