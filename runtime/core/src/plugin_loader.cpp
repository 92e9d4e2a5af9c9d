#include "edgestamp/core/plugin_loader.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/executable_layout.hpp"
#include "shared_library.hpp"

namespace edgestamp {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error("plugin " + quoted(path) + ": " + what);
}

const edgestamp_plugin_descriptor* call_entry_point(const std::string& path, void* handle) {
  ::dlerror();
  void* symbol = ::dlsym(handle, EDGESTAMP_PLUGIN_ENTRY_POINT);
  if (symbol == nullptr && ::dlsym(handle, EDGESTAMP_PLUGIN_ENTRY_POINT_V1) != nullptr) {
    throw Error("plugin " + quoted(path) + " was built for edgestamp ABI 1 (" +
                EDGESTAMP_PLUGIN_ENTRY_POINT_V1 + "), this host speaks ABI " +
                std::to_string(EDGESTAMP_ABI_VERSION) + ": rebuild it against this plugin_abi.h");
  }
  if (symbol == nullptr) {
    fail(path, "no symbol " + quoted(EDGESTAMP_PLUGIN_ENTRY_POINT) + ": not an edgestamp plugin");
  }
  // POSIX guarantees that a dlsym result converts to the function pointer it names.
  const auto entry = reinterpret_cast<edgestamp_plugin_entry_fn>(symbol);
  const edgestamp_plugin_descriptor* descriptor = entry();
  if (descriptor == nullptr) {
    fail(path, quoted(EDGESTAMP_PLUGIN_ENTRY_POINT) + " returned no descriptor");
  }
  return descriptor;
}

void check_size(const std::string& path, const char* name, std::uint32_t plugin_size,
                std::size_t host_size) {
  if (plugin_size == host_size) return;
  fail(path, std::string("struct ") + name + " is " + std::to_string(plugin_size) +
                 " bytes in the plugin but " + std::to_string(host_size) +
                 " bytes in this host (built against another plugin_abi.h)");
}

void require(const std::string& path, bool present, const std::string& field) {
  if (!present) fail(path, "descriptor has no " + field);
}

// Nothing but abi_version may be read before it matches: a plugin of another ABI may have a
// shorter descriptor. descriptor_size comes next, because it guards every later field.
void validate(const std::string& path, const edgestamp_plugin_descriptor& d) {
  if (d.abi_version != EDGESTAMP_ABI_VERSION) {
    throw Error("plugin " + quoted(path) + " was built for edgestamp ABI " +
                std::to_string(d.abi_version) + ", this host speaks ABI " +
                std::to_string(EDGESTAMP_ABI_VERSION));
  }
  check_size(path, "edgestamp_plugin_descriptor", d.descriptor_size,
             sizeof(edgestamp_plugin_descriptor));
  check_size(path, "edgestamp_event", d.event_size, sizeof(edgestamp_event));
  check_size(path, "edgestamp_sample", d.sample_size, sizeof(edgestamp_sample));
  check_size(path, "edgestamp_estimate", d.estimate_size, sizeof(edgestamp_estimate));
  check_size(path, "edgestamp_axis", d.axis_size, sizeof(edgestamp_axis));
  check_size(path, "edgestamp_param", d.param_size, sizeof(edgestamp_param));

  require(path, d.plugin_name != nullptr, "plugin_name");
  require(path, d.plugin_version != nullptr, "plugin_version");
  require(path, d.create != nullptr, "create function");
  require(path, d.destroy != nullptr, "destroy function");
  require(path, d.reset != nullptr, "reset function");
  require(path, d.update != nullptr, "update function");
  require(path, d.strategy_count == 0 || d.strategies != nullptr, "strategies array");
  for (std::uint32_t i = 0; i < d.strategy_count; ++i) {
    const edgestamp_strategy_info& s = d.strategies[i];
    const std::string which = "strategy " + std::to_string(i);
    require(path, s.name != nullptr, which + " name");
    require(path, s.summary != nullptr, which + " summary");
    require(path, s.parameters != nullptr, which + " parameters text");
  }
}

}  // namespace

PluginEstimator::PluginEstimator(std::shared_ptr<const PluginLibrary> library,
                                 edgestamp_estimator* handle)
    : library_(std::move(library)), descriptor_(nullptr), handle_(handle) {
  if (!library_ || handle_ == nullptr) throw Error("PluginEstimator needs a library and handle");
  descriptor_ = &library_->descriptor();
}

// The instance is destroyed before library_ is released, so the code that frees it is still
// mapped.
PluginEstimator::~PluginEstimator() { descriptor_->destroy(handle_); }

void PluginEstimator::reset() noexcept { descriptor_->reset(handle_); }

Estimate PluginEstimator::update(const Sample& sample) noexcept {
  Estimate estimate{};
  descriptor_->update(handle_, &sample, &estimate);
  return estimate;
}

std::string PluginEstimator::learned_state() const {
  if (descriptor_->get_state == nullptr) return {};
  std::string state(descriptor_->get_state(handle_, nullptr, 0), '\0');
  // The state may grow between the two calls (it does not while nothing updates, but a
  // plugin is not trusted on that): the second length is the one written.
  const std::size_t written = descriptor_->get_state(handle_, state.data(), state.size());
  state.resize(std::min(written, state.size()));
  return state;
}

std::string PluginEstimator::restore_state(const std::string& state) {
  if (descriptor_->set_state == nullptr) {
    return state.empty() ? std::string{} : "the plugin keeps no learned state";
  }
  std::array<char, 512> error{};
  if (descriptor_->set_state(handle_, state.data(), state.size(), error.data(), error.size()) ==
      0) {
    return {};
  }
  error.back() = '\0';
  const std::string message = one_line(error.data());
  return message.empty() ? "the plugin refused the state and gave no reason" : message;
}

std::shared_ptr<PluginLibrary> PluginLibrary::open(const std::string& path) {
  DlHandle handle = open_shared_library("plugin", path);
  const edgestamp_plugin_descriptor* descriptor = call_entry_point(path, handle.get());
  validate(path, *descriptor);
  // The constructor is private, which rules out make_shared.
  std::shared_ptr<PluginLibrary> library{new PluginLibrary(path, handle.get(), descriptor)};
  handle.release();
  return library;
}

std::shared_ptr<PluginLibrary> PluginLibrary::open_shared(const std::string& path) {
  // Keyed by the file, not the text of its path: "./lib.so", a symlink and the absolute path
  // are one library. Weak: a plugin nobody uses any more is closed as before.
  struct Entry {
    dev_t device;
    ino_t inode;
    std::weak_ptr<PluginLibrary> library;
  };
  static std::mutex mutex;
  static std::vector<Entry> opened;
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return open(path);  // open() names the problem
  const std::lock_guard<std::mutex> lock(mutex);
  std::erase_if(opened, [](const Entry& e) { return e.library.expired(); });
  for (const Entry& e : opened) {
    if (e.device != info.st_dev || e.inode != info.st_ino) continue;
    if (auto library = e.library.lock()) return library;
  }
  std::shared_ptr<PluginLibrary> library = open(path);
  opened.push_back({info.st_dev, info.st_ino, library});
  return library;
}

PluginLibrary::PluginLibrary(std::string path, void* handle,
                             const edgestamp_plugin_descriptor* descriptor)
    : path_(std::move(path)), handle_(handle), descriptor_(descriptor) {}

PluginLibrary::~PluginLibrary() { ::dlclose(handle_); }

std::vector<std::string> PluginLibrary::strategy_names() const {
  std::vector<std::string> names;
  names.reserve(descriptor_->strategy_count);
  for (std::uint32_t i = 0; i < descriptor_->strategy_count; ++i) {
    names.emplace_back(descriptor_->strategies[i].name);
  }
  return names;
}

bool PluginLibrary::has_strategy(const std::string& name) const {
  for (std::uint32_t i = 0; i < descriptor_->strategy_count; ++i) {
    if (name == descriptor_->strategies[i].name) return true;
  }
  return false;
}

std::string PluginLibrary::alias_target(const std::string& name) const {
  static constexpr std::string_view kPrefix = "alias of ";
  for (std::uint32_t i = 0; i < descriptor_->strategy_count; ++i) {
    const edgestamp_strategy_info& info = descriptor_->strategies[i];
    if (name != info.name || info.summary == nullptr) continue;
    const std::string_view summary = info.summary;
    const std::size_t colon = summary.find(':');
    if (summary.substr(0, kPrefix.size()) != kPrefix || colon == std::string_view::npos) return {};
    return std::string(summary.substr(kPrefix.size(), colon - kPrefix.size()));
  }
  return {};
}

bool PluginLibrary::takes_parameter(const std::string& strategy, const std::string& key) const {
  for (std::uint32_t i = 0; i < descriptor_->strategy_count; ++i) {
    const edgestamp_strategy_info& info = descriptor_->strategies[i];
    if (strategy != info.name || info.parameters == nullptr) continue;
    const std::string_view listing = info.parameters;
    for (std::size_t at = 0; at < listing.size();) {
      const std::size_t end = std::min(listing.find('\n', at), listing.size());
      const std::string_view line = listing.substr(at, end - at);
      const std::size_t first = line.find_first_not_of(' ');
      if (first != std::string_view::npos) {
        const std::string_view word = line.substr(first, line.find(' ', first) - first);
        if (word == key) return true;
      }
      at = end + 1;
    }
  }
  return false;
}

std::vector<Parameter> PluginLibrary::host_parameters(const std::string& strategy,
                                                      const std::vector<Parameter>& configured,
                                                      double controller_rate_hz) const {
  std::vector<Parameter> added;
  const auto configured_key = [&](const std::string& key) {
    return std::any_of(configured.begin(), configured.end(),
                       [&](const Parameter& p) { return p.key == key; });
  };
  if (controller_rate_hz > 0.0 && takes_parameter(strategy, "rate_hz") &&
      !configured_key("rate_hz")) {
    std::array<char, 32> text{};
    std::snprintf(text.data(), text.size(), "%.17g", controller_rate_hz);
    added.push_back({"rate_hz", text.data()});
  }
  return added;
}

std::unique_ptr<Estimator> PluginLibrary::create_for_host(const std::string& estimator_name,
                                                          const std::string& strategy,
                                                          const Axis& axis,
                                                          const std::vector<Parameter>& parameters,
                                                          double controller_rate_hz) const {
  std::vector<Parameter> all = parameters;
  for (Parameter& p : host_parameters(strategy, parameters, controller_rate_hz)) {
    all.push_back(std::move(p));
  }
  return create(estimator_name, strategy, axis, all);
}

std::unique_ptr<Estimator> PluginLibrary::create(const std::string& estimator_name,
                                                 const std::string& strategy, const Axis& axis,
                                                 const std::vector<Parameter>& parameters) const {
  if (!has_strategy(strategy)) {
    std::string offers;
    for (const std::string& name : strategy_names()) {
      offers += (offers.empty() ? "" : ", ") + name;
    }
    throw Error("estimator " + quoted(estimator_name) + ": unknown strategy " + quoted(strategy) +
                " (plugin " + quoted(path_) + " offers: " + (offers.empty() ? "none" : offers) +
                ")");
  }

  std::vector<edgestamp_param> params;
  params.reserve(parameters.size());
  for (const Parameter& p : parameters) params.push_back({p.key.c_str(), p.value.c_str()});

  std::array<char, 512> error{};
  edgestamp_estimator* handle = descriptor_->create(strategy.c_str(), &axis, params.data(),
                                                    params.size(), error.data(), error.size());
  if (handle == nullptr) {
    error.back() = '\0';  // in case the plugin filled the buffer without terminating it
    std::string message = one_line(error.data());
    if (message.empty()) message = "the plugin refused to create it and gave no reason";
    throw Error("estimator " + quoted(estimator_name) + " (" + strategy + "): " + message);
  }
  try {
    return std::make_unique<PluginEstimator>(shared_from_this(), handle);
  } catch (...) {
    descriptor_->destroy(handle);
    throw;
  }
}

std::string default_plugin_path() {
  const char* from_env = std::getenv("EDGESTAMP_PLUGIN");
  if (from_env != nullptr && *from_env != '\0') return from_env;
  return (executable_layout().plugin_directory / "libedgestamp_estimators.so").string();
}

std::string resolve_plugin_path(const std::string& flag, const std::string& config_value) {
  if (!flag.empty()) return flag;
  if (!config_value.empty()) return config_value;
  return default_plugin_path();
}

}  // namespace edgestamp
