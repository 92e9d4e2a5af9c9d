// This process's own Fast DDS data-sharing segments in /dev/shm: what a clean shutdown must
// leave none of.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace edgestamp::test {

// Fast DDS names a data-sharing segment fast_datasharing_<GUID prefix>_<entity>, the prefix as
// "01.0f.hh.hh.pp.pp...": bytes 4 and 5 are the low 16 bits of the process id.
inline std::vector<std::string> own_datasharing_segments() {
  char mine[32];
  const unsigned pid = static_cast<unsigned>(::getpid());
  std::snprintf(mine, sizeof mine, ".%02x.%02x.", pid & 0xffu, (pid >> 8) & 0xffu);
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fast_datasharing_", 0) == 0 && name.find(mine) == 28) found.push_back(name);
  }
  return found;
}

}  // namespace edgestamp::test
