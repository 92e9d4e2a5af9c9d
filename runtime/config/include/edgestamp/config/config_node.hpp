// Strict reading of YAML configuration: every value is checked for type and range, every
// key that is not read is an error, and every message is one line that names the file,
// the line and the key path ("demo.yaml:12: card.profile.amplitude_rad: ...").
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace edgestamp {

// `text` in single quotes for a one-line message: control and non-ASCII bytes as \xNN, so a
// name with a NUL or a newline neither cuts nor splits the line; clipped after 256 bytes.
std::string in_quotes(const std::string& text);

class ConfigNode {
 public:
  // Parses `path`; YAML syntax errors become Error("FILE:LINE:COL: ...").
  static ConfigNode load_file(const std::string& path);
  // ... then applies `overrides`, each "KEY.PATH=VALUE" as the command line's --set gives it
  // (config_overrides.cpp: the syntax). The readers then check the overridden keys as any
  // other, and a message about one names it as "--set KEY.PATH=VALUE: " instead of a line.
  static ConfigNode load_file(const std::string& path, const std::vector<std::string>& overrides);
  // `loaded` (a root just parsed, held by nothing else) with `overrides` applied as above.
  static ConfigNode with_overrides(ConfigNode loaded, const std::vector<std::string>& overrides);
  static ConfigNode from_string(const std::string& text, const std::string& name);

  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  ConfigNode(const ConfigNode&) = default;
  ConfigNode(ConfigNode&&) = default;
  // YAML::Node's assignment writes through to the node it refers to (changing every other
  // holder of it); a ConfigNode assignment must only rebind.
  ConfigNode& operator=(const ConfigNode& other);
  ConfigNode& operator=(ConfigNode&& other) { return *this = other; }
  ~ConfigNode() = default;

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const YAML::Node& yaml() const { return node_; }
  int line() const;  // 1-based; 0 when unknown
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }

  bool has(const std::string& key) const;
  // A child map or sequence; required unless `optional_` is used.
  ConfigNode child(const std::string& key) const;
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  std::vector<ConfigNode> elements() const;  // this node must be a sequence

  // Scalars with range checks; the overloads without a fallback make the key required.
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  double positive_number(const std::string& key, std::optional<double> fallback = {}) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                       std::int64_t max) const;
  std::uint64_t unsigned_integer(const std::string& key, std::uint64_t fallback) const;
  std::string text(const std::string& key) const;
  std::string text(const std::string& key, const std::string& fallback) const;
  // A file's path: as text(), but a relative one is made relative to the folder of the
  // configuration file (not the working directory), so a config and the files beside it move
  // together. Absolute paths, empty values and a value given by --set (relative to the
  // working directory, as any command-line path) are returned as written.
  std::string path_value(const std::string& key) const;
  std::string path_value(const std::string& key, const std::string& fallback) const;
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed) const;
  bool boolean(const std::string& key, bool fallback) const;

  // `node` (a variant of part of this configuration: a sweep point, an axis's card) read as
  // the node at `path` of the same file, with the same --set overrides.
  ConfigNode derived(YAML::Node node, std::string path) const;

  // This node's scalar as text (for plugin parameters, which the plugin checks itself).
  std::string scalar() const;
  // Marks a key as read without interpreting it (its value is passed on elsewhere).
  void mark_used(const std::string& key) const;
  // Every key of this map that nothing read is an error naming it and the known keys.
  void reject_unknown() const;
  std::vector<std::string> keys() const;

  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_at(const std::string& key, const std::string& what) const;

 private:
  // One --set: the path of the node it replaced (as path() spells it) and its text.
  using Overrides = std::vector<std::pair<std::string, std::string>>;

  ConfigNode at(const std::string& key) const;
  // "FILE:LINE: " for a message about the node at `path`, or "--set K=V: " when a --set gave it.
  std::string where(const std::string& path, int line) const;
  const std::string* override_of(const std::string& path) const;
  std::string resolved(const std::string& key, const std::string& value) const;
  // Fails unless this node is a map, or absent / null (read as an empty map).
  void require_map() const;
  std::string child_path(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
  std::shared_ptr<const Overrides> overrides_;
};

// A number as configs may write it: decimal, or a multiple of pi ("pi/2", "-pi", "3*pi/4").
std::optional<double> parse_config_number(const std::string& text);

// `over` merged key by key into `base` (maps recursively, anything else replaced). The
// result shares unchanged children with the inputs, so they keep their file positions;
// neither input is modified.
YAML::Node merged_yaml(const YAML::Node& base, const YAML::Node& over);
// `map` with the value at path[0].path[1]... replaced by `value`, sharing the rest.
YAML::Node with_yaml_value(const YAML::Node& map, const std::vector<std::string>& path,
                           const YAML::Node& value);

// "FILE:LINE: " for messages about a node (or "FILE: " when the line is unknown).
std::string location(const std::string& file, int line);

}  // namespace edgestamp
