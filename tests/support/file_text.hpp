// The whole text of a file, byte for byte: what a test compares a node's or a command's
// output against.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace edgestamp::test {

// "" when the file cannot be read.
inline std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace edgestamp::test
