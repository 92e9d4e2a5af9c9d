// The plugin's single exported symbol and the C shims behind its descriptor. Nothing
// thrown inside the plugin crosses the C boundary.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "edgestamp/plugin_abi.h"
#include "parameters.hpp"
#include "strategy_registry.hpp"

namespace edgestamp {
namespace {

void write_error(char* error, std::size_t error_size, const std::string& message) {
  if (error != nullptr && error_size > 0) std::snprintf(error, error_size, "%s", message.c_str());
}

Estimator* as_estimator(edgestamp_estimator* handle) {
  return reinterpret_cast<Estimator*>(handle);
}

edgestamp_estimator* create(const char* strategy, const edgestamp_axis* axis,
                            const edgestamp_param* params, std::size_t param_count, char* error,
                            std::size_t error_size) {
  try {
    if (strategy == nullptr || axis == nullptr || (params == nullptr && param_count > 0)) {
      write_error(error, error_size, "create() called with a null argument");
      return nullptr;
    }
    auto estimator = create_strategy(strategy, *axis, params, param_count);
    if (!estimator) {
      write_error(error, error_size, std::string("unknown strategy '") + strategy + "'");
      return nullptr;
    }
    return reinterpret_cast<edgestamp_estimator*>(estimator.release());
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
  } catch (...) {
    write_error(error, error_size, "unknown error while creating the estimator");
  }
  return nullptr;
}

void destroy(edgestamp_estimator* handle) { delete as_estimator(handle); }

void reset(edgestamp_estimator* handle) {
  if (handle != nullptr) as_estimator(handle)->reset();
}

void update(edgestamp_estimator* handle, const edgestamp_sample* sample,
            edgestamp_estimate* estimate) {
  if (estimate == nullptr) return;
  if (handle == nullptr || sample == nullptr) {
    *estimate = edgestamp_estimate{};
    estimate->status = EDGESTAMP_STATUS_BAD_INPUT;
    return;
  }
  *estimate = as_estimator(handle)->update(*sample);
}

std::size_t get_state(const edgestamp_estimator* handle, char* buffer, std::size_t size) {
  if (handle == nullptr) return 0;
  try {
    const std::string state = reinterpret_cast<const Estimator*>(handle)->learned_state();
    if (buffer != nullptr) std::memcpy(buffer, state.data(), std::min(size, state.size()));
    return state.size();
  } catch (...) {
    return 0;  // out of memory: nothing to save rather than an exception across the C ABI
  }
}

int set_state(edgestamp_estimator* handle, const char* state, std::size_t state_size, char* error,
              std::size_t error_size) {
  try {
    if (handle == nullptr || (state == nullptr && state_size > 0)) {
      write_error(error, error_size, "set_state() called with a null argument");
      return 1;
    }
    const std::string message =
        as_estimator(handle)->restore_state(std::string(state == nullptr ? "" : state, state_size));
    if (message.empty()) return 0;
    write_error(error, error_size, message);
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
  }
  return 1;
}

edgestamp_plugin_descriptor make_descriptor() {
  const auto infos = strategy_infos();
  edgestamp_plugin_descriptor d{};
  d.abi_version = EDGESTAMP_ABI_VERSION;
  d.descriptor_size = sizeof(edgestamp_plugin_descriptor);
  d.event_size = sizeof(edgestamp_event);
  d.sample_size = sizeof(edgestamp_sample);
  d.estimate_size = sizeof(edgestamp_estimate);
  d.axis_size = sizeof(edgestamp_axis);
  d.param_size = sizeof(edgestamp_param);
  d.strategy_count = static_cast<std::uint32_t>(infos.size());
  d.plugin_name = "edgestamp_estimators";
  d.plugin_version = EDGESTAMP_PLUGIN_VERSION;
  d.strategies = infos.data();
  d.create = create;
  d.destroy = destroy;
  d.reset = reset;
  d.update = update;
  d.get_state = get_state;
  d.set_state = set_state;
  return d;
}

}  // namespace
}  // namespace edgestamp

EDGESTAMP_PLUGIN_EXPORT const edgestamp_plugin_descriptor* edgestamp_plugin_v2(void) {
  static const edgestamp_plugin_descriptor descriptor = edgestamp::make_descriptor();
  return &descriptor;
}
