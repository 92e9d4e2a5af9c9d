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

TEST(ShmZombies, RemovesUnlockedOldSegmentsAndPortsKeepsLockedFreshAndForeignFiles) {
  const test::TempDir dir;
  const fs::path d = dir.path();
  // A dead node's segment and port: lock files nobody holds.
  touch(d / "fastrtps_0123456789abcdef", true);
  touch(d / "fastrtps_0123456789abcdef_el", true);
  touch(d / "fastrtps_port7411", true);
  touch(d / "fastrtps_port7411_el", true);
  touch(d / "sem.fastrtps_port7411_mutex", true);
  // A live node's port: its lock file held (shared, as an owner does).
  touch(d / "fastrtps_port7413", true);
  touch(d / "fastrtps_port7413_el", true);
  const int held = ::open((d / "fastrtps_port7413_el").c_str(), O_RDONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_SH), 0);
  // A node starting right now, not locked yet; and files of others.
  touch(d / "fastrtps_fedcba9876543210", false);
  touch(d / "fastrtps_fedcba9876543210_el", false);
  touch(d / "other_program_el", true);
  touch(d / "fastrtps_port7411_el.bak", true);

  const ShmZombies removed = remove_shm_zombies(d);
  ::close(held);
  EXPECT_EQ(removed.segments, 1u);
  EXPECT_EQ(removed.ports, 1u);
  EXPECT_EQ(removed.in_use, 1u);
  for (const char* gone :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7411",
        "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex"}) {
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  }
  for (const char* kept :
       {"fastrtps_port7413", "fastrtps_port7413_el", "fastrtps_fedcba9876543210",
        "fastrtps_fedcba9876543210_el", "other_program_el", "fastrtps_port7411_el.bak"}) {
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  }
}

TEST(ShmZombies, AMissingDirectoryIsNoError) {
  const ShmZombies removed = remove_shm_zombies("/nonexistent/edgestamp/shm");
  EXPECT_EQ(removed.segments + removed.ports + removed.in_use, 0u);
}

}  // namespace
}  // namespace edgestamp
