// The command line's `--set KEY.PATH=VALUE` and the paths a configuration names: the two places
// where a ConfigNode's value does not come from the file as written.
//
// KEY.PATH is the key path the error messages print: map keys joined by '.', a list element
// by its index in brackets (`estimators[1].skip`, 0-based as the messages count), or, as the
// sweeps of compare write it, by the `name` of the element (`estimators.ts.skip`,
// `scenarios.fast.card.rate_hz`). VALUE is YAML (`3`, `pi/2`, `[a, b]`, `{type: sine}`); an
// empty VALUE is the empty text. Keys that do not exist yet are added (and maps on the way):
// the reader then refuses an unknown one as usual, naming the --set.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

// One step of a key path: a map key, or a list element by index or by name.
struct Step {
  std::string key;
  bool is_index = false;
  std::size_t index = 0;
};

[[noreturn]] void refuse(const std::string& text, const std::string& what) {
  throw Error("--set " + in_quotes(text) + ": " + what);
}

std::vector<Step> parse_steps(const std::string& text, const std::string& key_path) {
  std::vector<Step> steps;
  std::size_t at = 0;
  while (at < key_path.size()) {
    if (key_path[at] == '[') {
      const std::size_t close = key_path.find(']', at);
      const std::string digits =
          close == std::string::npos ? "" : key_path.substr(at + 1, close - at - 1);
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos) {
        refuse(text, "a list index is a whole number in brackets, e.g. estimators[1].skip");
      }
      if (steps.empty()) refuse(text, "an index needs the list's key before it");
      steps.push_back({"", true, std::stoul(digits)});
      at = close + 1;
      if (at < key_path.size() && key_path[at] == '.') ++at;
      continue;
    }
    const std::size_t end = std::min(key_path.find_first_of(".[", at), key_path.size());
    if (end == at) refuse(text, "an empty key in the key path");
    steps.push_back({key_path.substr(at, end - at), false, 0});
    at = end;
    if (at < key_path.size() && key_path[at] == '.') {
      ++at;
      if (at == key_path.size()) refuse(text, "the key path ends with '.'");
    }
  }
  return steps;
}

// A map's child read through the const operator[]: the other one adds the key to the map.
YAML::Node child_of(const YAML::Node& map, const std::string& key) { return map[key]; }

std::string names_of(const YAML::Node& list) {
  std::string names;
  for (const YAML::Node& element : list) {
    if (element.IsMap() && element["name"] && element["name"].IsScalar()) {
      names += (names.empty() ? "" : ", ") + escaped(element["name"].Scalar(), 64);
    }
  }
  return names.empty() ? "none has a name" : "names: " + names;
}

// `node` rebuilt without its positions: parsed from the command line, its "line 1" is no line
// of the file (the messages name the --set instead).
YAML::Node unmarked(const YAML::Node& node) {
  if (node.IsScalar()) return YAML::Node(node.Scalar());
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const YAML::Node& element : node) out.push_back(unmarked(element));
    return out;
  }
  if (node.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& entry : node) out[unmarked(entry.first)] = unmarked(entry.second);
    return out;
  }
  return YAML::Node();
}

// Writes `value` at `steps` into `root` (a tree of our own, just parsed: changed in place)
// and returns the path of the replaced node as ConfigNode::path() spells it.
std::string apply_one(YAML::Node root, const std::vector<Step>& steps, const YAML::Node& value,
                      const std::string& text) {
  YAML::Node node = root;
  std::string path;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& step = steps[i];
    const bool last = i + 1 == steps.size();
    if (node.IsSequence()) {
      std::size_t index = step.index;
      if (!step.is_index) {
        index = node.size();
        for (std::size_t k = 0; k < node.size(); ++k) {
          const YAML::Node element = node[k];
          const YAML::Node name = element.IsMap() ? child_of(element, "name") : YAML::Node();
          if (name && name.IsScalar() && name.Scalar() == step.key) index = k;
        }
        if (index == node.size()) {
          refuse(text, (path.empty() ? "the list" : path) + " has no element named " +
                           in_quotes(step.key) + " (" + names_of(node) + ")");
        }
      } else if (index >= node.size()) {
        refuse(text, path + (node.size() == 0 ? " is empty"
                                              : " has elements [0] to [" +
                                                    std::to_string(node.size() - 1) + "]"));
      }
      path += "[" + std::to_string(index) + "]";
      if (last) {
        node[index] = value;
      } else {
        YAML::Node next = node[index];
        node.reset(next);
      }
      continue;
    }
    if (step.is_index) refuse(text, path + " is not a list");
    if (node.IsScalar()) refuse(text, path + " is a single value, not a map of keys");
    if (!node.IsMap()) node = YAML::Node(YAML::NodeType::Map);  // null: an empty section
    path += (path.empty() ? "" : ".") + step.key;
    if (last) {
      node[step.key] = value;
    } else {
      const YAML::Node existing = child_of(node, step.key);
      if (!existing.IsDefined() || existing.IsNull()) {
        node[step.key] = YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node next = node[step.key];
      node.reset(next);  // rebinds: assignment would write through to the map's child
    }
  }
  return path;
}

}  // namespace

ConfigNode ConfigNode::load_file(const std::string& path,
                                 const std::vector<std::string>& overrides) {
  return with_overrides(load_file(path), overrides);
}

ConfigNode ConfigNode::with_overrides(ConfigNode loaded,
                                      const std::vector<std::string>& overrides) {
  if (overrides.empty()) return loaded;
  // Changed in place: the tree was just parsed and nothing else holds it, and every node the
  // overrides leave alone keeps its line for the messages (YAML::Clone would drop them all).
  YAML::Node root = loaded.node_;
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) loaded.fail("the configuration must be a map of keys");
  auto applied = std::make_shared<Overrides>();
  for (const std::string& text : overrides) {
    const std::size_t equals = text.find('=');
    if (equals == std::string::npos || equals == 0) {
      refuse(text, "give KEY.PATH=VALUE, e.g. card.errors.seed=3 or estimators.ts.skip=2");
    }
    const std::vector<Step> steps = parse_steps(text, text.substr(0, equals));
    const std::string written = text.substr(equals + 1);
    YAML::Node value;
    try {
      value = unmarked(written.empty() ? YAML::Node(std::string()) : YAML::Load(written));
    } catch (const YAML::Exception& e) {
      refuse(text, "the value is not valid YAML: " + e.msg);
    }
    applied->emplace_back(apply_one(root, steps, value, text), text);
  }
  ConfigNode out(root, loaded.file_, "");
  out.overrides_ = std::move(applied);
  return out;
}

const std::string* ConfigNode::override_of(const std::string& path) const {
  if (!overrides_) return nullptr;
  // The last --set of a path wins, as in the tree.
  for (auto it = overrides_->rbegin(); it != overrides_->rend(); ++it) {
    const std::string& set = it->first;
    if (path == set || (path.size() > set.size() && path.compare(0, set.size(), set) == 0 &&
                        (path[set.size()] == '.' || path[set.size()] == '['))) {
      return &it->second;
    }
  }
  return nullptr;
}

std::string ConfigNode::where(const std::string& path, int at_line) const {
  if (const std::string* set = override_of(path)) return "--set " + escaped(*set, 256) + ": ";
  return location(*file_, at_line);
}

std::string ConfigNode::resolved(const std::string& key, const std::string& value) const {
  if (value.empty() || override_of(child_path(key)) != nullptr) return value;
  const std::filesystem::path written(value);
  if (written.is_absolute()) return value;
  std::filesystem::path folder = std::filesystem::path(*file_).parent_path();
  std::error_code error;
  if (folder.empty()) {
    // A file in the working directory, or the name of a configuration given as a string
    // (from_string), which has no folder: then the path stays as written.
    if (!std::filesystem::is_regular_file(*file_, error)) return value;
    folder = ".";
  }
  // Absolute: the same file is the same text whichever folder the command ran from (a learned
  // table binds to its driver's path; two estimators' calibration files are compared).
  const std::filesystem::path path = std::filesystem::absolute(folder / written, error);
  return (error ? folder / written : path).lexically_normal().string();
}

std::string ConfigNode::path_value(const std::string& key) const {
  return resolved(key, text(key));
}

std::string ConfigNode::path_value(const std::string& key, const std::string& fallback) const {
  // A fallback is the program's, not the file's: as given.
  if (!has(key)) return text(key, fallback);
  return resolved(key, text(key));
}

}  // namespace edgestamp
