#include "edgestamp/config/config_node.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/file_access.hpp"

namespace edgestamp {

namespace {

// A configuration is a few kilobytes; anything this large is the wrong file.
constexpr std::uint64_t kMaxConfigBytes = std::uint64_t{16} * 1024 * 1024;

std::optional<double> parse_plain_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  if (*first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  if (error != std::errc() || end != last || !std::isfinite(value)) return std::nullopt;
  return value;
}

// Numbers, or multiples of pi as angles are usually written: "pi/2", "-pi", "2*pi", "3*pi/4".
std::optional<double> parse_number(std::string text) {
  std::erase(text, ' ');
  if (auto plain = parse_plain_number(text)) return plain;
  const auto pi_at = text.find("pi");
  if (pi_at == std::string::npos) return std::nullopt;
  double factor = 1.0;
  std::string before = text.substr(0, pi_at);
  if (before == "-") {
    factor = -1.0;
  } else if (!before.empty()) {
    if (before.back() != '*') return std::nullopt;
    before.pop_back();
    const auto k = parse_plain_number(before);
    if (!k) return std::nullopt;
    factor = *k;
  }
  double divisor = 1.0;
  const std::string after = text.substr(pi_at + 2);
  if (!after.empty()) {
    if (after.front() != '/') return std::nullopt;
    const auto d = parse_plain_number(after.substr(1));
    if (!d || *d == 0.0) return std::nullopt;
    divisor = *d;
  }
  return factor * std::numbers::pi / divisor;
}

// New map nodes that share their children with the originals, so the children keep the
// file positions (marks) that error messages quote. Nothing shared is ever modified.
YAML::Node shallow_copy_map(const YAML::Node& map) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& entry : map) out[entry.first] = entry.second;
  return out;
}

YAML::Node with_value_at(const YAML::Node& map, const std::vector<std::string>& path,
                         std::size_t depth, const YAML::Node& value) {
  const bool is_map = map.IsDefined() && map.IsMap();
  YAML::Node out = is_map ? shallow_copy_map(map) : YAML::Node(YAML::NodeType::Map);
  const std::string& key = path[depth];
  if (depth + 1 == path.size()) {
    out[key] = value;
  } else {
    // Indexing a missing key gives an invalid node, and indexing that throws
    // YAML::InvalidNode (a sweep key naming a path that does not exist): start empty instead.
    const YAML::Node child = is_map ? map[key] : YAML::Node();
    out[key] = with_value_at(child, path, depth + 1, value);
  }
  return out;
}

// A YAML key may itself be a map or a list (`? [a, b]: 1`, `{x: 1}: 2`, or a tagged flow
// key); as<std::string>() would throw YAML::BadConversion, which is not an Error and escapes
// every caller's catch.
std::string key_text(const YAML::Node& key, const std::string& file) {
  if (!key.IsScalar()) {
    throw ConfigError(location(file, key.Mark().line + 1) +
                      "a key must be a plain word, not a map or a list");
  }
  return key.Scalar();
}

}  // namespace

YAML::Node merged_yaml(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsDefined() || !base.IsMap() || !over.IsMap()) return over;
  YAML::Node out = shallow_copy_map(base);
  for (const auto& entry : over) {
    if (!entry.first.IsScalar()) {
      // Kept as it is, for reject_unknown() to refuse with its file and line.
      out[entry.first] = entry.second;
      continue;
    }
    const std::string key = entry.first.Scalar();
    const YAML::Node value = merged_yaml(base[key], entry.second);
    // Node keys compare by identity, string keys by value: drop the base's entry first so
    // the map keeps one entry per key, with the override's position.
    out.remove(key);
    out[entry.first] = value;
  }
  return out;
}

YAML::Node with_yaml_value(const YAML::Node& map, const std::vector<std::string>& path,
                           const YAML::Node& value) {
  return with_value_at(map, path, 0, value);
}

std::optional<double> parse_config_number(const std::string& text) { return parse_number(text); }

std::string in_quotes(const std::string& text) { return "'" + escaped(text, 256) + "'"; }

std::string location(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
}

// Read with plain POSIX calls rather than YAML::LoadFile: a directory opens as an empty
// stream there, a FIFO without a writer blocks forever, and /dev/zero never ends.
static std::string read_config_text(const std::string& path) {
  const auto fail = [&](const std::string& what) -> Error { return Error(path + ": " + what); };
  const OpenedFile file = open_for_reading(path);
  if (file.error != 0) {
    throw fail("cannot open the configuration file: " + error_text(file.error));
  }
  if (S_ISDIR(file.info.st_mode)) throw fail("is a directory, not a configuration file");
  if (!file.regular()) {
    throw fail("is not a regular file (a FIFO, device or socket): give a configuration file");
  }
  if (file.size() > kMaxConfigBytes) {
    throw fail(std::to_string(file.size()) + " bytes: a configuration file is at most " +
               std::to_string(kMaxConfigBytes / (1024 * 1024)) + " MiB");
  }
  std::string text;
  text.reserve(static_cast<std::size_t>(file.size()));
  // A file that grows while it is read is read up to the limit and refused there.
  if (const int error = read_to_end(file.fd.get(), text, kMaxConfigBytes); error == EFBIG) {
    throw fail("grew beyond " + std::to_string(kMaxConfigBytes / (1024 * 1024)) +
               " MiB while it was read");
  } else if (error != 0) {
    throw fail("cannot be read: " + error_text(error));
  }
  return text;
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  const std::string text = read_config_text(path);
  try {
    return ConfigNode(YAML::Load(text), std::make_shared<const std::string>(path), "");
  } catch (const YAML::Exception& e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": invalid YAML: " + e.msg);
  }
}

ConfigNode ConfigNode::from_string(const std::string& text, const std::string& name) {
  try {
    return ConfigNode(YAML::Load(text), std::make_shared<const std::string>(name), "");
  } catch (const YAML::Exception& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
}

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {}

ConfigNode& ConfigNode::operator=(const ConfigNode& other) {
  node_.reset(other.node_);
  file_ = other.file_;
  path_ = other.path_;
  used_ = other.used_;
  overrides_ = other.overrides_;
  return *this;
}

int ConfigNode::line() const {
  const YAML::Mark mark = node_.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

std::string ConfigNode::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void ConfigNode::fail(const std::string& what) const {
  throw ConfigError(where(path_, line()) + (path_.empty() ? "" : path_ + ": ") + what);
}

void ConfigNode::fail_at(const std::string& key, const std::string& what) const {
  const int key_line = has(key) ? at(key).line() : line();
  throw ConfigError(where(child_path(key), key_line) + child_path(key) + ": " + what);
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

void ConfigNode::require_map() const {
  // A scalar or a list where keys are expected (`errors: 3`, `profile: sine`) would
  // otherwise read as an empty map: every key its default, the user's value ignored.
  // Absent and null nodes are empty maps on purpose (an optional section left out).
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) fail("expected a map of keys");
}

ConfigNode ConfigNode::at(const std::string& key) const {
  used_->insert(key);
  return derived(node_[key], child_path(key));
}

ConfigNode ConfigNode::derived(YAML::Node node, std::string path) const {
  ConfigNode out(std::move(node), file_, std::move(path));
  out.overrides_ = overrides_;
  return out;
}

void ConfigNode::mark_used(const std::string& key) const { used_->insert(key); }

ConfigNode ConfigNode::child(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map of keys");
  if (!has(key)) fail_at(key, "missing (required)");
  return at(key);
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return std::nullopt;
  }
  return at(key);
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!node_.IsSequence()) fail("expected a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.push_back(derived(node_[i], path_ + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::string ConfigNode::scalar() const {
  if (!node_.IsScalar()) fail("expected a single value, not a list or map");
  return node_.Scalar();
}

double ConfigNode::number(const std::string& key) const {
  require_map();
  if (!has(key)) fail_at(key, "missing (required)");
  const ConfigNode value = at(key);
  const auto parsed = parse_number(value.scalar());
  if (!parsed) value.fail(in_quotes(value.scalar()) + " is not a finite number");
  return *parsed;
}

double ConfigNode::number(const std::string& key, double fallback) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return fallback;
  }
  return number(key);
}

double ConfigNode::positive_number(const std::string& key, std::optional<double> fallback) const {
  const double value = fallback ? number(key, *fallback) : number(key);
  if (!(value > 0.0)) {
    // Shortest text that reads back as the value: "-1000", not std::to_string's "-1000.000000".
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, value).ptr;
    fail_at(key, std::string(text, end) + " must be > 0");
  }
  return value;
}

std::int64_t ConfigNode::integer(const std::string& key, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return fallback;
  }
  const ConfigNode value = at(key);
  const std::string text = value.scalar();
  std::int64_t parsed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (error != std::errc() || end != text.data() + text.size()) {
    value.fail(in_quotes(text) + " is not an integer");
  }
  if (parsed < min || parsed > max) {
    value.fail(text + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
               "]");
  }
  return parsed;
}

std::uint64_t ConfigNode::unsigned_integer(const std::string& key, std::uint64_t fallback) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return fallback;
  }
  const ConfigNode value = at(key);
  const std::string text = value.scalar();
  std::uint64_t parsed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (text.empty() || text[0] == '-' || error != std::errc() || end != text.data() + text.size()) {
    value.fail(in_quotes(text) + " is not an unsigned integer");
  }
  return parsed;
}

std::string ConfigNode::text(const std::string& key) const {
  require_map();
  if (!has(key)) fail_at(key, "missing (required)");
  return at(key).scalar();
}

std::string ConfigNode::text(const std::string& key, const std::string& fallback) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return fallback;
  }
  return text(key);
}

std::string ConfigNode::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) const {
  const std::string value = text(key, fallback);
  for (const std::string& option : allowed) {
    if (option == value) return value;
  }
  std::string list;
  for (const std::string& option : allowed) list += (list.empty() ? "" : ", ") + option;
  fail_at(key, in_quotes(value) + " is not one of: " + list);
}

bool ConfigNode::boolean(const std::string& key, bool fallback) const {
  require_map();
  if (!has(key)) {
    used_->insert(key);
    return fallback;
  }
  const std::string value = text(key);
  if (value == "true" || value == "yes" || value == "on") return true;
  if (value == "false" || value == "no" || value == "off") return false;
  fail_at(key, in_quotes(value) + " is not true or false");
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& entry : node_) out.push_back(key_text(entry.first, *file_));
  return out;
}

void ConfigNode::reject_unknown() const {
  if (!node_.IsMap()) return;
  // YAML forbids a key twice in one map, but yaml-cpp keeps both and every lookup finds the
  // first: the later value, usually the one the user just added, would be ignored.
  std::map<std::string, int> first_line;
  for (const auto& entry : node_) {
    const std::string key = key_text(entry.first, *file_);
    const int line = entry.first.Mark().line + 1;
    if (const auto [it, inserted] = first_line.emplace(key, line); !inserted) {
      throw ConfigError(where(child_path(key), line) + child_path(key) +
                        ": given twice (first on line " + std::to_string(it->second) + ")");
    }
  }
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();  // the loop above checked every key
    if (used_->count(key) != 0) continue;
    std::string known;
    for (const std::string& name : *used_) known += (known.empty() ? "" : ", ") + name;
    throw ConfigError(where(child_path(key), entry.first.Mark().line + 1) + child_path(key) +
                      ": unknown key" + (known.empty() ? "" : " (known here: " + known + ")"));
  }
}

}  // namespace edgestamp
