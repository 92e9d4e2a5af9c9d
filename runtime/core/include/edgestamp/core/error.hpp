// Configuration-time errors of the runtime. Real-time paths never throw; everything that
// reads files, configs or plugins throws Error with a one-line message naming the file,
// key or value, and the command line turns it into "edgestamp: error: ..." and exit code 2.
#pragma once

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

}  // namespace edgestamp
