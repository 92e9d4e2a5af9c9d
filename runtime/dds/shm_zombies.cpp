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
  ShmZombies found;
  std::error_code error;
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, segment_lock)) continue;
    std::error_code stat_error;
    const auto written = std::filesystem::last_write_time(entry.path(), stat_error);
    if (stat_error || now - written < min_age) continue;
    if (locked(entry.path())) {
      ++found.in_use;
      continue;
    }
    remove_quietly(dir / name.substr(0, name.size() - 3));  // the segment, without "_el"
    remove_quietly(entry.path());
    ++found.segments;
  }
  return found;
}

int metatraffic_unicast_port(int domain_id, int participant_id) {
  return 7400 + 250 * domain_id + 10 + 2 * participant_id;
}

int user_unicast_port(int domain_id, int participant_id) {
  return 7400 + 250 * domain_id + 11 + 2 * participant_id;
}

int unused_shm_participant_id(int domain_id, int first_id, const std::filesystem::path& dir,
                              int max_id) {
  const auto exists = [&dir](int port) {
    std::error_code ignored;
    return std::filesystem::exists(dir / ("fastrtps_port" + std::to_string(port)), ignored);
  };
  for (int id = first_id; id <= max_id; ++id) {
    if (!exists(metatraffic_unicast_port(domain_id, id)) &&
        !exists(user_unicast_port(domain_id, id))) {
      return id;
    }
  }
  return -1;
}

}  // namespace edgestamp
