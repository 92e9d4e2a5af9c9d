// A calibration table that cannot be saved, through the CLI as a user runs it (issue 14, item
// 3): exit code 1 (a failure while the command ran; issue 16), exactly one error line naming the
// file, the previous table byte for byte as it was, and no temporary file left anywhere.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dds_test_config.hpp"
#include "file_text.hpp"
#include "in_child.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;
using test::shell_quoted;

// A compare config whose calibrating estimator keeps its table in `table`.
std::string write_config(const test::TempDir& dir, const fs::path& table) {
  return dir.write("cal.yaml", R"(
card:
  lines: 100
  duration_s: 2
  errors: {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15, seed: 3}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
                                   table.string() + R"("}
scenarios:
  - {name: sine}
)");
}

test::CliRun compare(const test::TempDir& dir, const std::string& config) {
  return test::run_cli(EDGESTAMP_CLI_PATH, "compare " + shell_quoted(config) +
                                               " --no-plots --out " +
                                               shell_quoted((dir.path() / "out").string()));
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().extension() == ".tmp") found.push_back(entry.path().string());
  }
  return found;
}

// "exit N\nSTDERR": what a child reports of a CLI run, compared in the parent.
std::string outcome(const test::CliRun& run) {
  return "exit " + std::to_string(run.exit_code) + "\n" + run.err;
}

std::string one_error(const fs::path& table, const std::string& why) {
  return "exit 1\nedgestamp: error: " + table.string() + ": cannot be saved: " + why + "\n";
}

// Learns a table in `table` with a first run that succeeds.
std::string learn(const test::TempDir& dir, const fs::path& table) {
  const test::CliRun first = compare(dir, write_config(dir, table));
  EXPECT_EQ(first.exit_code, 0) << first.err;
  return test::file_text(table);
}

TEST(LearnedStateCli, ASaveIntoAMissingDirectoryExitsOneWithOneLineNamingTheFile) {
  const test::TempDir dir;
  const fs::path table = dir.path() / "no_such_dir" / "cal.txt";
  const test::CliRun run = compare(dir, write_config(dir, table));
  EXPECT_EQ(outcome(run), one_error(table, table.string() + ".tmp: No such file or directory"));
  EXPECT_EQ(temporaries(dir.path()), std::vector<std::string>{});
}

// A full disk without privileges: the CLI runs under a file size limit smaller than the table
// (SIGXFSZ ignored, so write() fails with EFBIG as on a full disk, instead of killing it).
TEST(LearnedStateCli, ASaveOverAFullDiskExitsOneAndKeepsThePreviousTable) {
  const test::TempDir dir;
  const fs::path table = dir.path() / "cal.txt";
  const std::string previous = learn(dir, table);
  ASSERT_GT(previous.size(), 8192u);
  const test::ChildResult child = test::run_in_child([&]() -> std::string {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{8192, 8192};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return "setrlimit failed";
    return outcome(compare(dir, write_config(dir, table)));
  });
  ASSERT_TRUE(child.finished);
  EXPECT_EQ(child.report, one_error(table, "write: File too large"));
  EXPECT_TRUE(test::file_text(table) == previous) << "the previous table changed";
  EXPECT_EQ(temporaries(dir.path()), std::vector<std::string>{});
}

// The same on a real tmpfs, full and read-only, in a mount namespace of the child's own (root
// only). The checks of the mounted directory happen in the child: the mount dies with it.
std::string on_tmpfs(const test::TempDir& dir, const std::string& previous, bool read_only) {
  if (::geteuid() != 0) return "skip: mounting a tmpfs needs root";
  if (std::string why = test::private_mount_namespace(); !why.empty()) return "skip: " + why;
  const fs::path mounted = dir.path() / "mounted";
  fs::create_directory(mounted);
  // Room for the previous table and one page more: the new table does not fit beside it.
  const std::size_t pages = (previous.size() + 4095) / 4096 + 1;
  const std::string size = read_only ? "1m" : std::to_string(pages * 4096);
  if (std::string why = test::mount_tmpfs(mounted.string(), size); !why.empty()) {
    return "skip: " + why;
  }
  const fs::path table = mounted / "cal.txt";
  std::ofstream(table, std::ios::binary) << previous;
  if (read_only) {
    if (std::string why = test::remount_read_only(mounted.string()); !why.empty()) {
      return "skip: " + why;
    }
  }
  std::string report = outcome(compare(dir, write_config(dir, table)));
  if (test::file_text(table) != previous) report += "the previous table changed\n";
  for (const std::string& t : temporaries(mounted)) report += "left " + t + "\n";
  return report;
}

TEST(LearnedStateCli, ASaveOnAFullOrReadOnlyFileSystemExitsOneAndKeepsThePreviousTable) {
  const test::TempDir dir;
  const std::string previous = learn(dir, dir.path() / "learned.txt");
  const fs::path table = dir.path() / "mounted" / "cal.txt";
  for (const bool read_only : {false, true}) {
    const test::ChildResult child =
        test::run_in_child([&] { return on_tmpfs(dir, previous, read_only); });
    ASSERT_TRUE(child.finished);
    if (child.report.rfind("skip: ", 0) == 0) GTEST_SKIP() << child.report;
    EXPECT_EQ(child.report, read_only
                                ? one_error(table, table.string() + ".tmp: Read-only file system")
                                : one_error(table, "write: No space left on device"));
  }
  EXPECT_EQ(temporaries(dir.path()), std::vector<std::string>{});
}

// The DDS path (`run`: card and host in one process) saves through the host: the same exit
// code and one error line (its statistics lines come before it).
TEST(LearnedStateCli, ASaveThatFailsAfterRunExitsOneWithOneErrorLine) {
  const test::TempDir dir;
  const fs::path table = dir.path() / "no_such_dir" / "cal.txt";
  const std::string config = dir.write("run.yaml", R"(
card:
  lines: 100
  duration_s: 1
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
                                                       table.string() + R"("}
dds: {domain_id: )" + std::to_string(test::unique_domain_id()) +
                                                       R"(, transport: intraprocess}
)");
  const test::CliRun run = test::run_cli(EDGESTAMP_CLI_PATH, "run " + shell_quoted(config));
  EXPECT_EQ(run.exit_code, 1) << run.err;
  std::vector<std::string> errors;
  std::istringstream lines(run.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("edgestamp: error: ", 0) == 0) errors.push_back(line);
  }
  EXPECT_EQ(errors, std::vector<std::string>{"edgestamp: error: " + table.string() +
                                             ": cannot be saved: " + table.string() +
                                             ".tmp: No such file or directory"})
      << run.err;
  EXPECT_EQ(temporaries(dir.path()), std::vector<std::string>{});
}

}  // namespace
}  // namespace edgestamp
