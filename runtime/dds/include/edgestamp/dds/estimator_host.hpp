// `edgestamp host`: subscribes to event batches, checks and decodes them, runs every
// configured estimator on every axis through the loaded plugin and publishes one estimate
// per estimator per batch (per_period: one estimate frame per event frame). Lost, repeated,
// reordered and invalid batches are counted and flagged; they never crash the host and never reach
// an estimator as garbage.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "edgestamp/dds/axis_pipeline.hpp"
#include "edgestamp/dds/chain_builder.hpp"
#include "edgestamp/dds/dds_context.hpp"
#include "edgestamp/dds/reader_thread.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

// Steady-clock stamps (ns) of one sample the host took: a batch, or a frame of many axes.
struct HostSampleTiming {
  std::uint64_t sequence = 0;
  long long publish_ns = 0;     // the card's publish stamp
  long long take_start_ns = 0;  // before the take that returned it
  long long taken_ns = 0;       // after it
  long long processed_ns = 0;   // checks, decoding and every estimator done
  long long written_ns = 0;     // its estimates written
  std::size_t batches = 0;      // axis batches in the sample
  std::size_t estimates = 0;    // estimates written for it
};

// Sees every sample's timing (`edgestamp scale`); called on the listener thread.
class HostProbe {
 public:
  virtual ~HostProbe() = default;
  virtual void on_sample(const HostSampleTiming& timing) = 0;
};

class EstimatorHost final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  // Creates the estimators of every configured axis up front, so a bad parameter fails at
  // start-up; axes that appear later get theirs on their first batch.
  EstimatorHost(const RuntimeConfig& config, std::shared_ptr<const PluginLibrary> plugin,
                DdsContext& dds);
  ~EstimatorHost() override;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  // A card silent for deadline_periods: its axes' estimates are republished flagged STALE.
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override;
  void on_liveliness_changed(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;
  HostStats stats() const;
  // Saves every axis's learned state (calibration_file: atomically, only what was learned).
  // Returns the files written; throws Error naming a file that could not be saved. Call when
  // the host stops; never called from the destructor (an error must reach the caller).
  std::size_t save_learned_state();
  // Optional instrumentation; null (the default) costs nothing.
  void set_probe(HostProbe* probe);
  eprosima::fastdds::dds::DataReader* reader() const { return reader_; }
  eprosima::fastdds::dds::DataWriter* writer() const { return writer_; }

  // Waits up to `timeout_s` for `count` matched writers of the events topic.
  bool wait_for_writers(int count, double timeout_s) const;
  // Waits up to `timeout_s` for `count` matched readers of the estimates topic.
  bool wait_for_estimate_readers(int count, double timeout_s) const;
  // Blocks until every estimate written has been acknowledged (reliable) or `timeout_s`.
  void flush(double timeout_s) const;

 private:
  AxisPipeline& pipeline(std::uint32_t axis);
  // Runs one batch (of the card writer `writer`) through its axis's pipeline and writes the
  // estimates; mutex_ held.
  void handle(const WireBatch& batch, const eprosima::fastdds::dds::InstanceHandle_t& writer,
              long long take_start_ns, long long taken_ns);
  // Runs every axis of a frame and writes one estimate frame; mutex_ held.
  void handle_frame(const msg::EncoderEventFrame& frame,
                    const eprosima::fastdds::dds::InstanceHandle_t& writer, long long take_start_ns,
                    long long taken_ns);
  void take_copies(eprosima::fastdds::dds::DataReader* reader);
  void take_loans(eprosima::fastdds::dds::DataReader* reader);
  void take_frames(eprosima::fastdds::dds::DataReader* reader);
  void write_estimates(std::size_t n, std::uint64_t& written);  // out_[0, n), per axis
  void learn_instance(const eprosima::fastdds::dds::InstanceHandle_t& handle, std::uint32_t axis,
                      long long taken_ns);
  void learn_frame_instance(const eprosima::fastdds::dds::InstanceHandle_t& handle,
                            const msg::EncoderEventFrame& frame, long long taken_ns);
  long long probe_stamp() const { return probe_ != nullptr ? steady_now_ns() : 0; }

  RuntimeConfig config_;  // the estimators of axes that appear later (estimators_of)
  std::vector<std::string> frame_names_;  // every axis's estimator names, for estimate frames
  void index_frame_names(AxisPipeline& pipeline) const;
  std::shared_ptr<const PluginLibrary> plugin_;
  std::map<std::uint32_t, std::unique_ptr<AxisPipeline>> axes_;
  // Each card's pipelines in the order of its frame's axes (they are never removed from
  // axes_): one lookup per frame instead of one per axis, which at 256 axes cost 5 % of the
  // host thread. An entry whose axis no longer matches is looked up again.
  std::map<std::uint32_t, std::vector<AxisPipeline*>> frame_pipelines_;
  static constexpr std::size_t kMaxCachedCards = 64;
  // Builds the chains of new or changed cards off the listener thread. After axes_: it is
  // destroyed (its thread joined) before the pipelines its builds refer to.
  ChainBuilder builder_;
  std::vector<msg::Estimate> out_;   // per_axis: what an axis's batch gives, as written
  std::vector<AxisResult> results_;  // per_period: the same, packed into the estimate frame
  std::array<msg::RawEvent, msg::MAX_BATCH_EVENTS> loaned_events_;  // a loan's, taken out
  bool loans_ = false;            // dds.zero_copy: loaned samples on data-sharing
  bool per_period_ = false;       // dds.samples: per_period
  msg::EncoderEventFrame frame_;  // reused: no allocation once grown to the card's size
  msg::EstimateFrame estimate_frame_;
  HostProbe* probe_ = nullptr;
  // The axes of each instance seen (an axis, or a card's frame), for the watchdog and for a
  // missed deadline's handle (Fast DDS 2.9's get_key_value is unsupported).
  struct Instance {
    std::vector<std::uint32_t> axes;
    long long last_ns = 0;  // steady clock of its newest sample
    bool stale = false;     // flagged since that sample
  };
  std::map<eprosima::fastdds::dds::InstanceHandle_t, Instance> instances_;
  // The watchdog: one thread, one wake-up per check, whatever the axis count. Flags silent
  // cards' axes STALE (stale_after_ns > 0) and, while the host has nothing to write, asserts
  // its writer's liveliness (assert_every_ns > 0: the writer's MANUAL_BY_TOPIC lease / 3).
  void watch(long long stale_after_ns, long long assert_every_ns);
  // What a silence republishes, collected under mutex_ and written without it.
  struct StaleWrites {
    std::vector<msg::Estimate> estimates;    // per_axis
    std::vector<msg::EstimateFrame> frames;  // per_period: one per silent card
    std::size_t axes = 0;
    void clear();
  };
  void collect_stale(const std::vector<std::uint32_t>& axes, StaleWrites& writes);  // locked
  void write_stale(StaleWrites& writes);  // mutex_ not held: takes it for the counts only
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread watchdog_;
  eprosima::fastdds::dds::DataWriter* writer_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  // dds.reader: waitset: the thread that takes instead of the listener. Stopped first in
  // the destructor, so no take runs while the rest goes away.
  std::unique_ptr<ReaderThread> reader_thread_;
  mutable std::mutex mutex_;  // the listener thread writes stats_, others read them
  // Every write of writer_, from the listener or the watchdog. Not the data lock: the watchdog
  // writes without that one. Fast DDS 2.9's generated type support serialises every key into
  // one buffer per type, so two threads writing one writer race in getKey (found by TSan).
  // Order: mutex_ before write_mutex_, never the other way.
  std::mutex write_mutex_;
  HostStats stats_;
};

}  // namespace edgestamp
