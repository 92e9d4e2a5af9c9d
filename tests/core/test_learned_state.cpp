// Learned-state files: what the host keeps of an estimator's learning (edge calibration
// tables), saved atomically, never half-written, never written when nothing was learned.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "expect_throw.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A stand-in for a learning estimator: its state is whatever it was last given or taught.
class Learner final : public Estimator {
 public:
  void reset() noexcept override {}
  Estimate update(const Sample&) noexcept override { return {}; }
  std::string learned_state() const override { return learned_; }
  std::string restore_state(const std::string& state) override {
    if (state.rfind("table ", 0) != 0) return "not a table";
    restored_ = state;
    return {};
  }
  std::string learned_;
  std::string restored_;
};

AxisChain chain_of(std::vector<Learner*>& learners, std::size_t n) {
  std::vector<std::unique_ptr<Estimator>> estimators;
  for (std::size_t i = 0; i < n; ++i) {
    auto learner = std::make_unique<Learner>();
    learners.push_back(learner.get());
    estimators.push_back(std::move(learner));
  }
  return AxisChain(CardProperties{}, std::move(estimators));
}

TEST(LearnedState, AbsentFileIsNothingToLoadAndNothingLearnedWritesNothing) {
  const test::TempDir dir;
  const std::string file = (dir.path() / "cal_0.csv").string();
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  load_learned_state(chain, {file});
  EXPECT_EQ(learners[0]->restored_, "");
  EXPECT_EQ(save_learned_state(chain, {file}), 0u);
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
  EXPECT_EQ(save_learned_state(chain, {a, b, ""}), 1u);
  EXPECT_EQ(contents(a), "table 1");
  EXPECT_FALSE(fs::exists(b));
  EXPECT_FALSE(fs::exists(a + ".tmp"));

  std::vector<Learner*> again;
  AxisChain next = chain_of(again, 3);
  load_learned_state(next, {a, b, ""});
  EXPECT_EQ(again[0]->restored_, "table 1");
}

TEST(LearnedState, AForeignOrCorruptFileIsAOneLineErrorNamingItAndIsKept) {
  const test::TempDir dir;
  const std::string file = dir.write("cal_0.csv", "a,b,c\n");
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  test::expect_throw<Error>([&] { load_learned_state(chain, {file}); }, {file, "not a table"});
  EXPECT_EQ(contents(file), "a,b,c\n");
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
    const std::string now = contents(file);
    ASSERT_TRUE(now == first || now == second)
        << "round " << round << ": " << now.size() << " bytes, not a whole table";
    if (fs::exists(file + ".tmp")) ++killed_mid_save;
  }
  // The test is only worth something if kills landed inside saves.
  EXPECT_GT(killed_mid_save, 0);
}

}  // namespace
}  // namespace edgestamp
