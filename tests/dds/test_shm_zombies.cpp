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

TEST(ShmZombies, AMissingDirectoryIsNoError) {
  const ShmZombies removed = remove_shm_zombies("/nonexistent/edgestamp/shm");
  EXPECT_EQ(removed.segments + removed.in_use, 0u);
}

}  // namespace
}  // namespace edgestamp
