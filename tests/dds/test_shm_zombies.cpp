// Removing what killed Fast DDS processes leave in /dev/shm, and nothing else.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "shm_zombies.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

void touch(const fs::path& file, bool old) {
  std::ofstream(file) << "x";
  if (old) fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::hours(1));
}

TEST(ShmZombies, RemovesUnlockedOldSegmentsAndKeepsPortsLockedFreshAndForeignFiles) {
  const test::TempDir dir;
  const fs::path d = dir.path();
  // A dead node's segment and port: lock files nobody holds.
  touch(d / "fastrtps_0123456789abcdef", true);
  touch(d / "fastrtps_0123456789abcdef_el", true);
  touch(d / "fastrtps_port7411", true);
  touch(d / "fastrtps_port7411_el", true);
  // A live node's segment: its lock file held (shared, as an owner does).
  touch(d / "fastrtps_00000000000000aa", true);
  touch(d / "fastrtps_00000000000000aa_el", true);
  const int held = ::open((d / "fastrtps_00000000000000aa_el").c_str(), O_RDONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_SH), 0);
  // A node starting right now, not locked yet; and files of others.
  touch(d / "fastrtps_fedcba9876543210", false);
  touch(d / "fastrtps_fedcba9876543210_el", false);
  touch(d / "other_program_el", true);
  touch(d / "fastrtps_0123456789abcdef_el.bak", true);

  const ShmZombies removed = remove_shm_zombies(d);
  ::close(held);
  EXPECT_EQ(removed.segments, 1u);
  EXPECT_EQ(removed.in_use, 1u);
  for (const char* gone : {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el"}) {
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  }
  // The dead port queue stays: it keeps its participant id from being taken again.
  for (const char* kept :
       {"fastrtps_port7411", "fastrtps_port7411_el", "fastrtps_00000000000000aa",
        "fastrtps_00000000000000aa_el", "fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el",
        "other_program_el", "fastrtps_0123456789abcdef_el.bak"}) {
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  }
}

TEST(ShmZombies, AParticipantIdIsUnusedOnlyWhenNeitherOfItsPortQueuesHasAFile) {
  const test::TempDir dir;
  const fs::path d = dir.path();
  EXPECT_EQ(metatraffic_unicast_port(0, 0), 7410);  // RTPS 9.6.1.1, Fast DDS's defaults
  EXPECT_EQ(user_unicast_port(0, 0), 7411);
  EXPECT_EQ(metatraffic_unicast_port(3, 2), 7400 + 750 + 10 + 4);
  EXPECT_EQ(unused_shm_participant_id(3, 0, d), 0);
  // id 0: a live or dead node's ports; id 1: only its user port is left; id 2 is free.
  touch(d / ("fastrtps_port" + std::to_string(metatraffic_unicast_port(3, 0))), true);
  touch(d / ("fastrtps_port" + std::to_string(user_unicast_port(3, 0))), true);
  touch(d / ("fastrtps_port" + std::to_string(user_unicast_port(3, 1))), true);
  EXPECT_EQ(unused_shm_participant_id(3, 0, d), 2);
  EXPECT_EQ(unused_shm_participant_id(3, 3, d), 3);
  EXPECT_EQ(unused_shm_participant_id(3, 0, d, 1), -1);  // none left below max_id
  EXPECT_EQ(unused_shm_participant_id(4, 0, d), 0);      // other domains are other ports
}

// A file descriptor of `file`, locked (LOCK_SH or LOCK_EX) as a Fast DDS owner or listener
// holds it; -1 on failure.
int open_locked(const fs::path& file, int how) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0 && ::flock(fd, how | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// A process about to exit without its teardown (the stop deadline) removes what Fast DDS's
// teardown would have: its own segments, and the port queues whose last user it is; never a
// queue another process listens on or maps, nor a killed listener's. `proc` is a stand-in
// for /proc: self/fd links to this process's real descriptors, maps of it and of another.
TEST(ShmZombies, AProcessExitingWithoutTeardownRemovesItsOwnFilesAndQueuesOnlyItUses) {
  const test::TempDir dir;
  const fs::path d = dir.path() / "shm";
  const fs::path proc = dir.path() / "proc";
  fs::create_directories(d);
  fs::create_directories(proc / "self" / "fd");
  fs::create_directories(proc / "4242");  // another process
  for (const char* name :
       {"fastrtps_00000000000000a1", "fastrtps_00000000000000a1_el", "fastrtps_00000000000000b2",
        "fastrtps_00000000000000b2_el", "fastrtps_port7411", "fastrtps_port7411_el",
        "sem.fastrtps_port7411_mutex", "fastrtps_port7400", "fastrtps_port7400_sl",
        "fastrtps_port7413", "fastrtps_port7413_el", "fastrtps_port7415", "fastrtps_port7417",
        "fastrtps_port7417_el", "fastrtps_port7419", "fastrtps_port7419_el", "other_program"}) {
    touch(d / name, true);
  }
  // Ours: a segment's lock (shared, as its owner holds it), and listeners' locks.
  const auto ours = [&](const char* lock, int how) {
    const int fd = open_locked(d / lock, how);
    ASSERT_GE(fd, 0) << lock;
    fs::create_symlink(d / lock, proc / "self" / "fd" / std::to_string(fd));
  };
  ours("fastrtps_00000000000000a1_el", LOCK_SH);
  ours("fastrtps_port7411_el", LOCK_EX);
  ours("fastrtps_port7400_sl", LOCK_SH);
  ours("fastrtps_port7413_el", LOCK_EX);
  // Another's: it listens on the multicast queue too, and a live node listens on 7419.
  const int other_multicast = open_locked(d / "fastrtps_port7400_sl", LOCK_SH);
  const int other_listener = open_locked(d / "fastrtps_port7419_el", LOCK_EX);
  ASSERT_GE(other_multicast, 0);
  ASSERT_GE(other_listener, 0);
  const auto mapping = [&](const fs::path& to) {
    return "7f0000000000-7f0000001000 rw-s 00000000 00:1a 42   " + (d / to).string() + "\n";
  };
  // We send to 7415 (its listener gone cleanly: no lock file), 7417 (a killed listener's
  // lock, unheld) and 7419; the other process maps our 7413.
  std::ofstream(proc / "self" / "maps")
      << mapping("fastrtps_port7411") << mapping("fastrtps_port7415")
      << mapping("fastrtps_port7417") << mapping("fastrtps_port7419")
      << mapping("fastrtps_port7413 (deleted)");
  std::ofstream(proc / "4242" / "maps") << mapping("fastrtps_port7413");

  const OwnShmFiles done = remove_own_shm_files(d, proc);
  ::close(other_multicast);
  ::close(other_listener);
  for (const char* gone :
       {"fastrtps_00000000000000a1", "fastrtps_00000000000000a1_el", "fastrtps_port7411",
        "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex", "fastrtps_port7415"}) {
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  }
  for (const char* kept :
       {"fastrtps_00000000000000b2", "fastrtps_00000000000000b2_el", "fastrtps_port7400",
        "fastrtps_port7400_sl", "fastrtps_port7413", "fastrtps_port7413_el", "fastrtps_port7417",
        "fastrtps_port7417_el", "fastrtps_port7419", "fastrtps_port7419_el", "other_program"}) {
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  }
  EXPECT_EQ(done.removed, 6u);
  EXPECT_EQ(done.kept, 2u) << "ours that others still use: 7400 and 7413";
}

TEST(ShmZombies, AMissingDirectoryIsNoError) {
  const ShmZombies removed = remove_shm_zombies("/nonexistent/edgestamp/shm");
  EXPECT_EQ(removed.segments + removed.in_use, 0u);
}

}  // namespace
}  // namespace edgestamp
