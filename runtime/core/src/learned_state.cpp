#include "edgestamp/core/learned_state.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <system_error>
#include <utility>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/file_access.hpp"

namespace edgestamp {

namespace {

constexpr const char* kHeader = "# edgestamp learned state 1";
constexpr const char* kHeaderStem = "# edgestamp learned state ";
// The plugin's own header: a file that starts with it was written before the envelope.
constexpr const char* kBareTableHeader = "edgestamp-edge-calibration";
// Header, axis, estimator, strategy, counts_per_rev, encoder, checksum.
constexpr std::size_t kEnvelopeLines = 7;
constexpr const char* kRelearn = "; delete it to relearn";

std::string why(int error) { return std::generic_category().message(error); }

// Returns 0 or the errno of the first failure.
int write_all(int fd, const std::string& text) {
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return ::fsync(fd) == 0 ? 0 : errno;
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// "key=value ..." -> key -> value (the values stay escaped: they are compared and shown).
std::map<std::string, std::string> words_of(const std::string& encoder) {
  std::map<std::string, std::string> words;
  std::size_t at = 0;
  while (at < encoder.size()) {
    std::size_t end = encoder.find(' ', at);
    if (end == std::string::npos) end = encoder.size();
    const std::string word = encoder.substr(at, end - at);
    const std::size_t equals = word.find('=');
    if (!word.empty()) {
      words[word.substr(0, equals)] = equals == std::string::npos ? "" : word.substr(equals + 1);
    }
    at = end + 1;
  }
  return words;
}

// Which keys of the card differ, for the refusal: "card.errors.seed 3 -> 4".
std::string changed_keys(const std::string& written, const std::string& now) {
  const auto before = words_of(written);
  const auto after = words_of(now);
  std::string changes;
  int shown = 0;
  const auto add = [&](const std::string& key, const std::string& from, const std::string& to) {
    if (++shown > 3) return;
    changes += (changes.empty() ? "" : ", ") + ("card." + key) + " " + from + " -> " + to;
  };
  for (const auto& [key, value] : before) {
    const auto it = after.find(key);
    const std::string other = it == after.end() ? "(none)" : it->second;
    if (other != value) add(key, value, other);
  }
  for (const auto& [key, value] : after) {
    if (before.find(key) == before.end()) add(key, "(none)", value);
  }
  if (shown > 3) changes += ", ...";
  return changes;
}

// The plugin numbers the lines of its own text: in the file they come after the envelope.
std::string shifted_line_numbers(const std::string& refusal) {
  const std::string stem = "line ";
  if (refusal.rfind(stem, 0) != 0) return refusal;
  std::size_t end = stem.size();
  while (end < refusal.size() && refusal[end] >= '0' && refusal[end] <= '9') ++end;
  if (end == stem.size() || end - stem.size() > 12) return refusal;
  const unsigned long long line = std::stoull(refusal.substr(stem.size(), end - stem.size()));
  return stem + std::to_string(line + kEnvelopeLines) + refusal.substr(end);
}

}  // namespace

std::string fnv1a64_hex(const std::string& text) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

std::string describe_card(const CardProperties& card) {
  return "source=batches counts_per_rev=" + number_text(card.counts_per_rev) +
         " clock_hz=" + number_text(card.clock_hz) +
         " counter_bits=" + std::to_string(card.widths.counter_bits) +
         " timestamp_bits=" + std::to_string(card.widths.timestamp_bits);
}

std::string escaped_word(const std::string& value) {
  std::string out;
  for (const char c : value) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte <= 0x20 || byte == 0x7f || c == '%' || c == '=') {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", byte);
      out += hex;
    } else {
      out += c;
    }
  }
  return out;
}

std::string wrap_learned_state(const LearnedStateOwner& owner, const std::string& body) {
  const std::string fields = std::string(kHeader) + "\n# axis " + escaped_word(owner.axis) +
                             "\n# estimator " + escaped_word(owner.estimator) + "\n# strategy " +
                             escaped_word(owner.strategy) + "\n# counts_per_rev " +
                             number_text(owner.counts_per_rev) + "\n# encoder " +
                             encoder_fingerprint(owner.encoder) + " " + owner.encoder + "\n";
  return fields + "# checksum fnv1a64 " + fnv1a64_hex(fields + body) + "\n" + body;
}

std::string unwrap_learned_state(const std::string& path, const LearnedStateOwner& owner,
                                 const std::string& text) {
  const auto refuse = [&](std::size_t line, const std::string& what) {
    return Error(path + ": line " + std::to_string(line) + ": " + what);
  };
  // The envelope's lines, each without its newline; `body_at` is where the plugin's text starts.
  std::vector<std::string> lines;
  std::vector<std::size_t> starts;
  std::size_t body_at = 0;
  while (lines.size() < kEnvelopeLines && body_at < text.size()) {
    starts.push_back(body_at);
    const std::size_t end = text.find('\n', body_at);
    if (end == std::string::npos) {
      lines.push_back(text.substr(body_at));
      body_at = text.size();
      break;
    }
    lines.push_back(text.substr(body_at, end - body_at));
    body_at = end + 1;
  }
  if (lines.empty()) throw refuse(1, std::string("file is empty") + kRelearn);
  if (lines[0] != kHeader) {
    if (lines[0].rfind(kHeaderStem, 0) == 0) {
      throw refuse(1, "learned state of format '" + lines[0].substr(std::strlen(kHeaderStem)) +
                          "', this edgestamp reads format 1" + kRelearn);
    }
    if (lines[0].rfind(kBareTableHeader, 0) == 0) {
      throw refuse(1, std::string("a table without the host's envelope (written before tables "
                                  "were bound to their encoder): the encoder it was learned on "
                                  "is unknown") +
                          kRelearn);
    }
    throw refuse(1,
                 std::string("not a learned-state file (expected '") + kHeader + "')" + kRelearn);
  }
  static const char* const kKeys[kEnvelopeLines] = {
      "", "axis", "estimator", "strategy", "counts_per_rev", "encoder", "checksum"};
  std::string values[kEnvelopeLines];
  for (std::size_t i = 1; i < kEnvelopeLines; ++i) {
    const std::string stem = std::string("# ") + kKeys[i] + " ";
    if (i >= lines.size() || lines[i].rfind(stem, 0) != 0) {
      throw refuse(i + 1,
                   "expected '" + stem + "...': the file was edited or truncated" + kRelearn);
    }
    values[i] = lines[i].substr(stem.size());
  }
  // A corrupt envelope cannot be trusted to say whose table it is: the checksum first.
  const std::string covered = text.substr(0, starts[6]) + text.substr(body_at);
  const std::string computed = "fnv1a64 " + fnv1a64_hex(covered);
  if (values[6] != computed) {
    throw refuse(7, "checksum mismatch: the table was edited or truncated (written '" + values[6] +
                        "', the content's '" + computed + "')" + kRelearn);
  }
  const std::pair<std::string, std::string> mismatches[] = {
      {escaped_word(owner.axis), "axis"},
      {escaped_word(owner.estimator), "estimator"},
      {escaped_word(owner.strategy), "strategy"}};
  for (std::size_t i = 1; i <= 3; ++i) {
    const auto& [expected, noun] = mismatches[i - 1];
    if (values[i] != expected) {
      throw refuse(i + 1,
                   "written for " + noun + " " + values[i] + ", this is " + noun + " " + expected);
    }
  }
  if (values[4] != number_text(owner.counts_per_rev)) {
    throw refuse(5, "written for counts_per_rev " + values[4] + ", this axis has " +
                        number_text(owner.counts_per_rev));
  }
  const std::string fingerprint = encoder_fingerprint(owner.encoder);
  const std::size_t space = values[5].find(' ');
  const std::string written_fingerprint = values[5].substr(0, space);
  const std::string written_encoder = space == std::string::npos ? "" : values[5].substr(space + 1);
  if (written_fingerprint != fingerprint || written_encoder != owner.encoder) {
    const std::string changes = changed_keys(written_encoder, owner.encoder);
    throw refuse(6, "encoder fingerprint " + written_fingerprint + " does not match this card's " +
                        fingerprint + (changes.empty() ? "" : " (" + changes + ")"));
  }
  return text.substr(body_at);
}

std::optional<std::string> read_state_file(const std::string& path, std::uint64_t max_bytes) {
  const auto fail = [&](const std::string& what) {
    return Error(path + ": cannot be read: " + what);
  };
  OpenedFile file = open_for_reading(path);
  if (file.error == ENOENT) return std::nullopt;  // nothing learned yet
  if (file.error != 0) throw fail(why(file.error));
  if (!file.regular()) {
    throw fail(std::string(file_kind(file.info.st_mode)) + ", not a regular file");
  }
  if (file.size() > max_bytes) {
    throw fail(std::to_string(file.size()) + " bytes, more than a table of this axis can have (" +
               std::to_string(max_bytes) + ")");
  }
  std::string text;
  text.reserve(static_cast<std::size_t>(file.size()));
  if (const int error = read_to_end(file.fd.get(), text, max_bytes); error == EFBIG) {
    throw fail("grew while it was read");
  } else if (error != 0) {
    throw fail(why(error));
  }
  return text;
}

void write_state_file(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  const auto fail = [&](const std::string& what, int error) {
    ::unlink(temporary.c_str());
    throw RuntimeFailure(path + ": cannot be saved: " + what +
                         (error != 0 ? ": " + why(error) : ""));
  };
  FileDescriptor fd(::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) {
    const int error = errno;
    throw RuntimeFailure(path + ": cannot be saved: " + temporary + ": " + why(error));
  }
  if (const int error = write_all(fd.get(), text); error != 0) fail("write", error);
  if (::close(fd.release()) != 0) fail("close", errno);
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("rename", errno);
  // The rename itself is durable only once the directory is.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  FileDescriptor dir(
      ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() >= 0) ::fsync(dir.get());
}

void load_learned_state(AxisChain& chain, const std::vector<LearnedStateFile>& files) {
  for (std::size_t i = 0; i < chain.size() && i < files.size(); ++i) {
    const LearnedStateFile& file = files[i];
    if (file.path.empty()) continue;
    // The envelope and a line of at most ~70 bytes per edge (three %.17g numbers), with room:
    // anything larger is not a table of this axis, and is not read into memory.
    const double counts = file.owner.counts_per_rev;
    const std::uint64_t max_bytes = counts > 0.0 && counts < 1e12
                                        ? 65536 + static_cast<std::uint64_t>(counts) * 160
                                        : UINT64_MAX;
    const std::optional<std::string> text = read_state_file(file.path, max_bytes);
    if (!text) continue;  // nothing learned yet: the file is written when the axis ends
    const std::string body = unwrap_learned_state(file.path, file.owner, *text);
    const std::string refused = chain.estimator(i).restore_state(body);
    if (!refused.empty()) throw Error(file.path + ": " + shifted_line_numbers(refused));
  }
}

std::size_t save_learned_state(const AxisChain& chain, const std::vector<LearnedStateFile>& files) {
  std::size_t written = 0;
  std::string first_failure;
  for (std::size_t i = 0; i < chain.size() && i < files.size(); ++i) {
    if (files[i].path.empty()) continue;
    const std::string state = chain.estimator(i).learned_state();
    if (state.empty()) continue;
    try {
      write_state_file(files[i].path, wrap_learned_state(files[i].owner, state));
      ++written;
    } catch (const Error& e) {
      if (first_failure.empty()) first_failure = e.what();
    }
  }
  // The first failure is reported; every other table was still tried. Saving is the run's
  // last step, so a failure is a run-time one (exit 1).
  if (!first_failure.empty()) throw RuntimeFailure(first_failure);
  return written;
}

}  // namespace edgestamp
