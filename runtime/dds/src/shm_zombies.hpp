// Shared-memory files a killed Fast DDS process leaves behind, and how a node starting next to
// them avoids them.
//
// Fast DDS 2.9 keeps its SHM transport's data segments and port queues as files in /dev/shm,
// each with an `_el` lock file its owner holds while alive. A SIGKILLed node leaves them all.
// A node restarted with the automatic participant id takes the dead node's id, so its port
// numbers, and listens on the dead node's port queues, which the surviving nodes still hold
// mapped: over shm, 3 to 5 in 10 restarted hosts were never discovered. So a node using shm
// takes the first participant id whose port queues have no file at all (live or dead), and
// removes the dead nodes' data segments (their names are never reused). The dead port queues
// are kept: removing them would free their ids for the same fate; `fastdds shm clean` removes
// them once the whole domain is down. docs/reliability.md has the measurements.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>

#include "edgestamp/dds/dds_context.hpp"

namespace edgestamp {

struct ShmZombies {
  std::size_t segments = 0;  // fastrtps_<16 hex> data segments removed (with their lock)
  std::size_t in_use = 0;    // segment lock files some live process holds: kept
};

// Removes the Fast DDS data segments in `dir` whose `_el` lock no process holds and whose
// lock file is older than `min_age` (a node starting right now may not have locked its own
// yet). Port queues are never removed. Never throws; files it cannot remove are left.
ShmZombies remove_shm_zombies(const std::filesystem::path& dir = "/dev/shm",
                              std::chrono::milliseconds min_age = std::chrono::seconds(1));

// The files of this process's own Fast DDS participants in `dir`, for a process about to end
// without their teardown (the deadline of a stopping node): what Fast DDS's teardown would
// have removed. A data segment `fastrtps_<id>` whose `_el` lock this process holds open
// (`proc`/self/fd) goes with its lock: its name is never reused, and a reader that maps it
// keeps its mapping. A port queue `fastrtps_port<N>` this process listens on (holds its `_el`
// or `_sl`) or sends to (maps it) goes, with its locks and `sem.<queue>_mutex`, when this
// process is its last user, as Fast DDS removes a queue when its last user closes it: no
// other process maps it (`proc`/<pid>/maps) and its lock files are ours or gone. A survivor
// that sends to a removed queue would go on writing into it, unseen by the next node on that
// port (docs/reliability.md, "shared memory"), so such a queue is kept, like a killed node's;
// and so is one whose unheld lock is not ours (a killed listener's). Never throws. Only for a
// process about to exit: it closes the descriptors of its port locks.
// (dds_context.hpp has the one for /dev/shm and /proc.)
OwnShmFiles remove_own_shm_files(const std::filesystem::path& dir,
                                 const std::filesystem::path& proc);

// The SHM port numbers of a participant (RTPS 9.6.1.1: 7400 + 250 domain + 10 + 2 id for
// metatraffic, + 11 + 2 id for user traffic; Fast DDS's defaults).
int metatraffic_unicast_port(int domain_id, int participant_id);
int user_unicast_port(int domain_id, int participant_id);

// The first participant id >= first_id (up to max_id) whose two unicast port queues have no
// file in `dir`; -1 when there is none.
int unused_shm_participant_id(int domain_id, int first_id = 0,
                              const std::filesystem::path& dir = "/dev/shm", int max_id = 119);

}  // namespace edgestamp
