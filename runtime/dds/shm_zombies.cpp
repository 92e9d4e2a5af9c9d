#include "shm_zombies.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <regex>
#include <string>
#include <system_error>

namespace edgestamp {
namespace {

// The owner holds the lock file flock()ed (shared or exclusive) while it lives.
bool locked(const std::filesystem::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return true;  // cannot tell: keep it
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);  // also drops our lock, if we got it
  return held;
}

void remove_quietly(const std::filesystem::path& file) {
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
}

}  // namespace

ShmZombies remove_shm_zombies(const std::filesystem::path& dir, std::chrono::milliseconds min_age) {
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}_el$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_el$");
  ShmZombies found;
  std::error_code error;
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    const bool is_segment = std::regex_match(name, segment_lock);
    const bool is_port = !is_segment && std::regex_match(name, port_lock);
    if (!is_segment && !is_port) continue;
    std::error_code stat_error;
    const auto written = std::filesystem::last_write_time(entry.path(), stat_error);
    if (stat_error || now - written < min_age) continue;
    if (locked(entry.path())) {
      ++found.in_use;
      continue;
    }
    const std::string base = name.substr(0, name.size() - 3);  // without "_el"
    remove_quietly(dir / base);
    remove_quietly(entry.path());
    if (is_port) {
      remove_quietly(dir / ("sem." + base + "_mutex"));  // the port's named POSIX semaphore
      ++found.ports;
    } else {
      ++found.segments;
    }
  }
  return found;
}

}  // namespace edgestamp
