// Loads an estimator plugin with dlopen, checks its descriptor before any other use, and
// wraps its C instances in the C++ Estimator interface.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "edgestamp/estimator.hpp"
#include "edgestamp/plugin_abi.h"

namespace edgestamp {

// One configuration parameter of an estimator, as written in the config file.
struct Parameter {
  std::string key;
  std::string value;
};

class PluginLibrary;

// An estimator instance living in a plugin. Keeps the library loaded for as long as the
// instance exists, so instances may outlive the PluginLibrary object that created them.
class PluginEstimator final : public Estimator {
 public:
  PluginEstimator(std::shared_ptr<const PluginLibrary> library, edgestamp_estimator* handle);
  ~PluginEstimator() override;
  PluginEstimator(const PluginEstimator&) = delete;
  PluginEstimator& operator=(const PluginEstimator&) = delete;

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;
  std::string learned_state() const override;
  std::string restore_state(const std::string& state) override;

 private:
  std::shared_ptr<const PluginLibrary> library_;
  const edgestamp_plugin_descriptor* descriptor_;
  edgestamp_estimator* handle_;
};

class PluginLibrary : public std::enable_shared_from_this<PluginLibrary> {
 public:
  // Opens `path` and validates it. Throws edgestamp::Error with a one-line message naming the
  // file for: a missing or unreadable file, a file that is not a shared library, a library
  // without EDGESTAMP_PLUGIN_ENTRY_POINT, a null descriptor, an ABI version or struct size
  // that differs from this host's (both versions in the message).
  static std::shared_ptr<PluginLibrary> open(const std::string& path);
  // open(), but a file this process already holds open (the same file by device and inode,
  // whatever the spelling of its path) is the same library: one command can name a plugin
  // for its default and again for single estimators and load it once. Not real-time.
  static std::shared_ptr<PluginLibrary> open_shared(const std::string& path);

  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::string& path() const { return path_; }
  const edgestamp_plugin_descriptor& descriptor() const { return *descriptor_; }
  std::vector<std::string> strategy_names() const;
  bool has_strategy(const std::string& name) const;
  // What an alias strategy resolves to: its summary begins "alias of <strategy>:"
  // (docs/plugins.md); "" for a strategy that is no alias or an unknown name.
  std::string alias_target(const std::string& name) const;
  // Whether `strategy` lists `key` among its parameters (its listing's first column).
  bool takes_parameter(const std::string& strategy, const std::string& key) const;
  // The keys the host fills in from what it knows of the axis when the config leaves them
  // out (docs/plugins.md, "Keys the host fills in"): today `rate_hz`, the rate the host
  // updates the estimator at, for a strategy that takes it. Returns only the added ones.
  std::vector<Parameter> host_parameters(const std::string& strategy,
                                         const std::vector<Parameter>& configured,
                                         double controller_rate_hz) const;

  // Creates a configured instance. `estimator_name` is the user's name for it (e.g. from the
  // config) and prefixes every message. Throws edgestamp::Error for an unknown strategy
  // (listing the known ones) or whatever the plugin reports for an invalid parameter.
  std::unique_ptr<Estimator> create(const std::string& estimator_name, const std::string& strategy,
                                    const Axis& axis,
                                    const std::vector<Parameter>& parameters) const;
  // The same, with host_parameters() added for a host updating it at `controller_rate_hz`.
  std::unique_ptr<Estimator> create_for_host(const std::string& estimator_name,
                                             const std::string& strategy, const Axis& axis,
                                             const std::vector<Parameter>& parameters,
                                             double controller_rate_hz) const;

 private:
  PluginLibrary(std::string path, void* handle, const edgestamp_plugin_descriptor* descriptor);

  std::string path_;
  void* handle_;
  const edgestamp_plugin_descriptor* descriptor_;
};

// Where the CLI looks for the plugin when none is given: $EDGESTAMP_PLUGIN if set, else
// libedgestamp_estimators.so in the running executable's plugin folder (executable_layout():
// build/lib in the build tree, lib/<multiarch>/edgestamp installed).
std::string default_plugin_path();

// The plugin a command loads: the --plugin flag, else the config's `plugin:`, else
// default_plugin_path(). Either path is used as given: the config readers have already made
// the config's relative to the config file's folder (ConfigNode::path_value), and --plugin is
// the command line's, relative to the working directory.
std::string resolve_plugin_path(const std::string& flag, const std::string& config_value = "");

}  // namespace edgestamp
