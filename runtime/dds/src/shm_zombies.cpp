#include "shm_zombies.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>
#include <string_view>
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

// fastrtps_<16 of [0-9a-z]>_el, a data segment's lock file (not std::regex: g++ 12 warns
// falsely inside it under -O2 with sanitizers).
bool is_segment_lock(const std::string& name) {
  constexpr std::string_view prefix = "fastrtps_", suffix = "_el";
  constexpr std::size_t id_length = 16;
  if (name.size() != prefix.size() + id_length + suffix.size()) return false;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  for (std::size_t i = prefix.size(); i < prefix.size() + id_length; ++i) {
    const char c = name[i];
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z'))) return false;
  }
  return true;
}

void remove_quietly(const std::filesystem::path& file) {
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
}

}  // namespace

ShmZombies remove_shm_zombies(const std::filesystem::path& dir, std::chrono::milliseconds min_age) {
  ShmZombies found;
  std::error_code error;
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (!is_segment_lock(name)) continue;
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
