// Shared-memory files a killed Fast DDS process leaves behind, and their removal at start-up.
//
// Fast DDS 2.9 keeps its SHM transport's segments and port queues as files in /dev/shm, each
// with an `_el` lock file that its owner holds locked while alive. A SIGKILLed node leaves
// them all. A node restarted under the same participant id then opens the dead node's port
// queue; over shm, 3 of 10 restarted hosts were never discovered (0 of 10 after removing
// the zombies first: docs/reliability.md). This is what `fastdds shm clean` (fastdds-tools)
// does, done by every node using shm before its participant exists.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>

namespace edgestamp {

struct ShmZombies {
  std::size_t segments = 0;  // fastrtps_<16 hex> segments removed (with their lock)
  std::size_t ports = 0;     // fastrtps_port<N> queues removed (with lock and mutex)
  std::size_t in_use = 0;    // lock files some live process holds: kept
};

// Removes the Fast DDS segments and ports in `dir` whose `_el` lock no process holds and
// whose lock file is older than `min_age` (a node starting right now may not have locked
// its own yet). Never throws; files it cannot remove are left.
ShmZombies remove_shm_zombies(const std::filesystem::path& dir = "/dev/shm",
                              std::chrono::milliseconds min_age = std::chrono::seconds(1));

}  // namespace edgestamp
