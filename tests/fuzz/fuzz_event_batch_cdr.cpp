// Bytes as received event-batch payloads -> the generated EncoderEventBatchPubSubType::deserialize
// (what the DataReader runs on every sample) -> AxisPipeline::process with the real plugin, as
// `edgestamp host` runs them. The input is cut into payloads of the type's serialized size
// (encapsulation + the fixed-size struct), so one input is a run of batches through one axis;
// a short last piece is a truncated payload. A crash, a sanitizer report, an exception out of
// process() (it runs in a DDS listener) or a non-finite estimate without a BAD_INPUT flag is a
// finding.
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/dds/estimator_host.hpp"
#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "guarded_type.hpp"

namespace {

// The estimator set of the paper's experiment, plus a register-file-sized fit.
const char* const kConfig = R"(
card: {lines: 100}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts0, type: time_stamping, events: 5, order: 2, skip: 0}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
  - {name: ts_wide, type: time_stamping, events: 16, order: 4, skip: 1}
)";

struct Host {
  std::shared_ptr<edgestamp::PluginLibrary> plugin =
      edgestamp::PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  edgestamp::RuntimeConfig config =
      edgestamp::load_runtime_config(edgestamp::ConfigNode::from_string(kConfig, "fuzz.yaml"));
  edgestamp::Guarded<edgestamp::msg::EncoderEventBatchPubSubType> type;
};

Host& host() {
  static Host* instance = new Host();  // never destroyed: the plugin stays loaded to the end
  return *instance;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Host& h = host();
  const std::size_t payload_size = h.type.m_typeSize;
  edgestamp::AxisPipeline pipeline(0, h.config.estimators, *h.plugin);
  edgestamp::HostStats stats;
  std::vector<edgestamp::msg::Estimate> out;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(payload_size));

  for (std::size_t offset = 0; offset < size; offset += payload_size) {
    const std::size_t length = std::min(payload_size, size - offset);
    std::memcpy(payload.data, data + offset, length);
    payload.length = static_cast<std::uint32_t>(length);
    edgestamp::msg::EncoderEventBatch batch;
    // The nodes' type (runtime/dds/src/guarded_type.hpp): a payload that does not deserialize
    // is refused, never thrown.
    if (!h.type.deserialize(&payload, &batch)) continue;

    const std::size_t n = pipeline.process(batch, stats, out);
    for (std::size_t i = 0; i < n; ++i) {
      const edgestamp::msg::Estimate& e = out[i];
      const bool finite = std::isfinite(e.position()) && std::isfinite(e.velocity()) &&
                          std::isfinite(e.acceleration()) && std::isfinite(e.sample_time_s());
      if (!finite && (e.status() & edgestamp::status::kBadInput) == 0) {
        std::fprintf(stderr,
                     "fuzz_event_batch_cdr: batch at byte %zu, estimator %zu: non-finite "
                     "estimate without BAD_INPUT: t %g position %g velocity %g acceleration %g "
                     "status 0x%x\n",
                     offset, i, e.sample_time_s(), e.position(), e.velocity(), e.acceleration(),
                     e.status());
        std::abort();
      }
    }
  }
  return 0;
}
