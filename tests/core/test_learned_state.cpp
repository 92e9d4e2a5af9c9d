// Learned-state files: what the host keeps of an estimator's learning (edge calibration
// tables), saved atomically, never half-written, never written when nothing was learned.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "expect_throw.hpp"
#include "file_text.hpp"
#include "in_child.hpp"
#include "learner.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

using test::chain_of;
using test::Learner;

// The files of a chain's estimators, all of one owner (axis 0 of a 400-count card).
std::vector<LearnedStateFile> files_of(const std::vector<std::string>& paths) {
  std::vector<LearnedStateFile> files;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    files.push_back({paths[i], {"0", "e" + std::to_string(i), "learner", 400.0, "type=test"}});
  }
  return files;
}

TEST(LearnedState, AbsentFileIsNothingToLoadAndNothingLearnedWritesNothing) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  load_learned_state(chain, files_of({file}));
  EXPECT_EQ(learners[0]->restored_, "");
  EXPECT_EQ(save_learned_state(chain, files_of({file})), 0u);
  EXPECT_FALSE(fs::exists(file)) << "an estimator that learned nothing writes no file";
}

TEST(LearnedState, RoundTripsAndSavesOnlyWhatLearned) {
  const test::TempDir dir;
  const std::string a = (dir.path() / "a.csv").string();
  const std::string b = (dir.path() / "b.csv").string();
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 3);
  learners[0]->learned_ = "table 1";
  learners[2]->learned_ = "table 3";  // no file configured for it: not saved
  EXPECT_EQ(save_learned_state(chain, files_of({a, b, ""})), 1u);
  // The host's envelope, then the estimator's text unchanged.
  const std::string saved = test::file_text(a);
  EXPECT_EQ(saved.rfind("# edgestamp learned state 1\n# axis 0\n# estimator e0\n", 0), 0u) << saved;
  EXPECT_EQ(saved.substr(saved.size() - 7), "table 1");
  EXPECT_FALSE(fs::exists(b));
  EXPECT_FALSE(fs::exists(a + ".tmp"));

  std::vector<Learner*> again;
  AxisChain next = chain_of(again, 3);
  load_learned_state(next, files_of({a, b, ""}));
  EXPECT_EQ(again[0]->restored_, "table 1");
}

TEST(LearnedState, AForeignOrCorruptFileIsAOneLineErrorNamingItAndIsKept) {
  const test::TempDir dir;
  const std::string file = dir.write("cal_0.csv", "a,b,c\n");
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  test::expect_throw<Error>([&] { load_learned_state(chain, files_of({file})); },
                            {file + ": line 1: not a learned-state file"});
  EXPECT_EQ(test::file_text(file), "a,b,c\n");
  // A whole envelope around a text the estimator refuses: its refusal, naming the file.
  const std::string wrapped =
      dir.write("cal_1.csv", wrap_learned_state(files_of({""})[0].owner, "a,b,c\n"));
  test::expect_throw<Error>([&] { load_learned_state(chain, files_of({wrapped})); },
                            {wrapped + ": not a table"});
  EXPECT_EQ(learners[0]->restored_, "");
}

TEST(LearnedState, AFailedSaveIsAnErrorNamingTheFileAndLeavesNoTemporary) {
  const test::TempDir dir;
  const std::string missing = (dir.path() / "no_such_dir" / "cal.csv").string();
  test::expect_throw<Error>([&] { write_state_file(missing, "table"); },
                            {missing, "cannot be saved"});
  // The parent is a file: the temporary cannot be created either.
  const std::string blocker = dir.write("blocker", "x");
  test::expect_throw<Error>([&] { write_state_file(blocker + "/cal.csv", "table"); },
                            {blocker + "/cal.csv", "cannot be saved"});
  // A directory where the table should be: written to the temporary, the rename fails, the
  // temporary is removed and the "table" (the directory) untouched.
  const fs::path occupied = dir.path() / "occupied";
  fs::create_directory(occupied);
  fs::create_directory(occupied / "keep");
  test::expect_throw<Error>([&] { write_state_file(occupied.string(), "table"); },
                            {occupied.string(), "rename"});
  EXPECT_FALSE(fs::exists(occupied.string() + ".tmp"));
  EXPECT_TRUE(fs::exists(occupied / "keep"));
}

// A child's outcome of a save over `previous`: the error (or "saved"), whether the previous
// table is still byte for byte there, and whether a temporary was left.
std::string failed_save_outcome(const std::string& file, const std::string& previous) {
  std::string message = "saved";
  try {
    write_state_file(file, std::string(64 << 10, 'n'));
  } catch (const Error& e) {
    message = e.what();
  }
  return message + "\n" + (test::file_text(file) == previous ? "kept" : "changed") + "\n" +
         (fs::exists(file + ".tmp") ? "temporary left" : "no temporary");
}

// Disk full without privileges: a file size limit (RLIMIT_FSIZE) makes write() fail with
// EFBIG once the temporary reaches it (SIGXFSZ ignored, as a host would see it).
TEST(LearnedState, ASaveBeyondTheFileSizeLimitFailsKeepsThePreviousTableAndNoTemporary) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  const std::string previous(1000, 'p');
  write_state_file(file, previous);
  const test::ChildResult child = test::run_in_child([&]() -> std::string {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return "setrlimit failed";
    return failed_save_outcome(file, previous);
  });
  ASSERT_TRUE(child.finished);
  EXPECT_EQ(child.report, file + ": cannot be saved: write: File too large\nkept\nno temporary");
  EXPECT_EQ(test::file_text(file), previous);
}

// A real full file system and a read-only one: tmpfs mounts in a mount namespace of the
// child's own (nothing outlives it). Needs root (CAP_SYS_ADMIN).
std::string in_own_tmpfs(const fs::path& dir, const std::function<std::string()>& body) {
  if (::geteuid() != 0) return "skip: mounting a tmpfs needs root";
  if (std::string why = test::private_mount_namespace(); !why.empty()) return "skip: " + why;
  if (std::string why = test::mount_tmpfs(dir.string(), "8k"); !why.empty()) return "skip: " + why;
  return body();
}

TEST(LearnedState, ASaveToAFullFileSystemFailsKeepsThePreviousTableAndNoTemporary) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  const std::string previous(1000, 'p');
  const test::ChildResult child = test::run_in_child([&] {
    return in_own_tmpfs(dir.path(), [&] {
      write_state_file(file, previous);  // 8 KiB hold it, not the 64 KiB of the next one
      return failed_save_outcome(file, previous);
    });
  });
  ASSERT_TRUE(child.finished);
  if (child.report.rfind("skip: ", 0) == 0) GTEST_SKIP() << child.report;
  EXPECT_EQ(child.report,
            file + ": cannot be saved: write: No space left on device\nkept\nno temporary");
}

TEST(LearnedState, ASaveToAReadOnlyFileSystemFailsAndKeepsThePreviousTable) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  const std::string previous(1000, 'p');
  const test::ChildResult child = test::run_in_child([&] {
    return in_own_tmpfs(dir.path(), [&]() -> std::string {
      write_state_file(file, previous);
      if (std::string why = test::remount_read_only(dir.path().string()); !why.empty()) {
        return "skip: " + why;
      }
      return failed_save_outcome(file, previous);
    });
  });
  ASSERT_TRUE(child.finished);
  if (child.report.rfind("skip: ", 0) == 0) GTEST_SKIP() << child.report;
  EXPECT_EQ(child.report, file + ": cannot be saved: " + file +
                              ".tmp: Read-only file system\nkept\nno temporary");
}

// Anything but a regular file is refused before it is opened: a directory with a one-line
// error naming it (it once gave the plugin's "line 0"), a FIFO without blocking forever.
TEST(LearnedState, ADirectoryOrAFifoIsRefusedInOneLineNamingItWithoutBlocking) {
  const test::TempDir dir;
  const std::string directory = (dir.path() / "cal_0.csv").string();
  const std::string fifo = (dir.path() / "cal_1.csv").string();
  fs::create_directory(directory);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const test::ChildResult child = test::run_in_child(
      [&] {
        std::string report;
        for (const std::string& path : {directory, fifo}) {
          std::vector<Learner*> learners;
          AxisChain chain = chain_of(learners, 1);
          try {
            load_learned_state(chain, files_of({path}));
            report += "loaded\n";
          } catch (const Error& e) {
            report += std::string(e.what()) + "\n";
          }
        }
        return report;
      },
      std::chrono::seconds(5));
  ASSERT_TRUE(child.finished) << "reading the calibration file blocked";
  EXPECT_EQ(child.report, directory + ": cannot be read: a directory, not a regular file\n" + fifo +
                              ": cannot be read: a FIFO, not a regular file\n");
  EXPECT_TRUE(fs::is_directory(directory));
  EXPECT_TRUE(fs::is_fifo(fifo));
}

// The save a host does when it stops, killed at random moments: the file is always one whole
// table, the previous or the new one, never a mix or a truncation.
TEST(LearnedState, SigkillDuringSavesLeavesAWholeTable) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  // Big enough that a save takes a while (the kill lands inside one most of the time).
  const std::string first(4 << 20, 'a');
  const std::string second(3 << 20, 'b');
  write_state_file(file, first);
  std::mt19937 random(7);
  int killed_mid_save = 0;
  for (int round = 0; round < 12; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) {
        try {
          write_state_file(file, i % 2 == 0 ? second : first);
        } catch (...) {
          ::_exit(3);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + random() % 30000));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child saved nothing or failed";
    const std::string now = test::file_text(file);
    ASSERT_TRUE(now == first || now == second)
        << "round " << round << ": " << now.size() << " bytes, not a whole table";
    if (fs::exists(file + ".tmp")) ++killed_mid_save;
  }
  // The test is only worth something if kills landed inside saves.
  EXPECT_GT(killed_mid_save, 0);
}

}  // namespace
}  // namespace edgestamp
