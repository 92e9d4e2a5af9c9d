#include "shm_zombies.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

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

bool remove_quietly(const std::filesystem::path& file) {
  std::error_code ignored;
  return std::filesystem::remove(file, ignored);
}

bool ends_with(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// fastrtps_port<digits>_el or _sl: a port queue's listener lock; the queue's name, or "".
std::string port_of_lock(const std::string& name) {
  constexpr std::string_view prefix = "fastrtps_port";
  if (name.rfind(prefix, 0) != 0 || !(ends_with(name, "_el") || ends_with(name, "_sl"))) return "";
  const std::string queue = name.substr(0, name.size() - 3);
  if (queue.size() == prefix.size()) return "";
  for (std::size_t i = prefix.size(); i < queue.size(); ++i) {
    if (queue[i] < '0' || queue[i] > '9') return "";
  }
  return queue;
}

// Whether a process other than `self` maps `file`. A process whose maps this one may not read
// is skipped: another user's (or a container's init, which nobody may read), never a node of
// ours, which runs as the same user and can be read.
bool mapped_elsewhere(const std::filesystem::path& proc, const std::string& self,
                      const std::filesystem::path& file) {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(proc, error)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid == self) {
      continue;
    }
    std::ifstream maps(entry.path() / "maps");
    if (!maps) continue;  // exited meanwhile, or not ours to read
    for (std::string line; std::getline(maps, line);) {
      if (ends_with(line, " " + file.string())) return true;
    }
  }
  return false;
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

OwnShmFiles remove_own_shm_files(const std::filesystem::path& dir,
                                 const std::filesystem::path& proc) {
  OwnShmFiles done;
  // This process's descriptors of files in `dir` (lock files), by name.
  std::vector<std::pair<int, std::string>> open_files;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(proc / "self" / "fd", error)) {
    std::error_code link_error;
    const std::filesystem::path target = std::filesystem::read_symlink(entry.path(), link_error);
    if (link_error || target.parent_path() != dir) continue;
    open_files.emplace_back(std::atoi(entry.path().filename().c_str()), target.filename().string());
  }
  std::set<std::string> our_locks, listened, queues;
  for (const auto& [fd, name] : open_files) {
    if (is_segment_lock(name)) {
      done.removed += remove_quietly(dir / name.substr(0, name.size() - 3));
      done.removed += remove_quietly(dir / name);
      continue;
    }
    const std::string queue = port_of_lock(name);
    if (queue.empty()) continue;
    our_locks.insert(name);
    listened.insert(queue);
    queues.insert(queue);
    ::close(fd);  // all our listeners' locks first, so that another's shows below
  }
  // Queues this process sends to are mapped too (and counted in their users).
  std::ifstream maps(proc / "self" / "maps");
  const std::string prefix = (dir / "fastrtps_port").string();
  for (std::string line; std::getline(maps, line);) {
    const std::size_t at = line.find(prefix);
    if (at == std::string::npos) continue;
    const std::string name = std::filesystem::path(line.substr(at)).filename().string();
    if (name.size() > 13 && name.find_first_not_of("0123456789", 13) == std::string::npos) {
      queues.insert(name);
    }
  }
  const std::string self = std::to_string(::getpid());
  for (const std::string& queue : queues) {
    // Fast DDS removes a queue when its last user closes it. Ours is the last use when no
    // other process maps it and its listener locks are ours or gone; a lock file nobody
    // holds that is not ours is a killed listener's, whose use is never given back: kept.
    bool last_user = !mapped_elsewhere(proc, self, dir / queue);
    for (const char* suffix : {"_el", "_sl"}) {
      const std::string lock = queue + suffix;
      std::error_code ignored;
      if (!std::filesystem::exists(dir / lock, ignored)) continue;
      if (locked(dir / lock) || our_locks.count(lock) == 0) last_user = false;
    }
    if (!last_user) {
      done.kept += listened.count(queue);
      continue;
    }
    for (const char* suffix : {"", "_el", "_sl"}) {
      done.removed += remove_quietly(dir / (queue + suffix));
    }
    done.removed += remove_quietly(dir / ("sem." + queue + "_mutex"));
  }
  return done;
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
