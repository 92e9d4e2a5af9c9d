// Errors of the runtime. Real-time paths never throw; everything that reads files, configs or
// plugins throws Error with a one-line message naming the file, key or value, and the command
// line turns it into "edgestamp: error: ..." and exit code 2 (the user's input is wrong). A
// failure of a run whose input was fine (a card driver's read, Fast DDS refusing an entity, a
// write to a full disk) is a RuntimeFailure: the same one line, exit code 1, so a script or a
// supervisor can tell "fix the config" from "retry or look at the machine".
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace edgestamp {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// An Error that already names its configuration file, line and key (ConfigNode throws
// these): code that adds a location to library errors passes it on unchanged, so a message
// never carries two locations.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A failure while a command ran, not of its configuration, files or options: exit 1.
class RuntimeFailure : public Error {
 public:
  using Error::Error;
};

// `text` for a one-line message: control and non-ASCII bytes as \xNN (a NUL or a newline
// in a name or a file would cut or split the line; a UTF-8 byte order mark is shown as
// such), clipped after `max_shown` bytes with "...".
inline std::string escaped(const std::string& text, std::size_t max_shown) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c >= 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (text.size() > max_shown) out += "...";
  return out;
}

}  // namespace edgestamp
