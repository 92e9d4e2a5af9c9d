// `compare` gives byte for byte the numbers it gave before the runtime was restructured: the
// same estimates through the one per-axis chain, the same learned edge table through the
// host's learned-state files instead of the plugin's own file I/O (tests/compare/golden/).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "file_text.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = EDGESTAMP_SOURCE_DIR;

void expect_golden_summary(const std::string& example) {
  const test::TempDir dir;
  const test::CliRun run =
      test::run_cli(EDGESTAMP_CLI_PATH,
                    "compare " + test::shell_quoted(kSource / "examples" / (example + ".yaml")) +
                        " --no-plots --out " + test::shell_quoted(dir.path()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string golden =
      test::file_text(kSource / "tests/compare/golden" / (example + "_summary.csv"));
  ASSERT_FALSE(golden.empty());
  EXPECT_TRUE(test::file_text(dir.path() / "summary.csv") == golden)
      << example << ": summary.csv differs from tests/compare/golden/" << example << "_summary.csv";
}

TEST(Golden, PaperExperimentSummaryIsByteIdentical) { expect_golden_summary("paper_experiment"); }

TEST(Golden, EdgeCalibrationSummaryIsByteIdentical) { expect_golden_summary("edge_calibration"); }

TEST(Golden, TheLearnedEdgeTableIsByteIdentical) {
  const test::TempDir dir;
  // The example's calibration_file is relative to the config's folder (issue 16): a copy of
  // the example, run from another directory, writes its table beside the copy.
  fs::copy_file(kSource / "examples/learned_edge_table.yaml", dir.path() / "table.yaml");
  const std::string command = "cd / && " + test::shell_quoted(EDGESTAMP_CLI_PATH) + " compare " +
                              test::shell_quoted(dir.path() / "table.yaml") + " --no-plots --out " +
                              test::shell_quoted(dir.path() / "out");
  const test::CliRun run = test::run_cli("/bin/sh", "-c " + test::shell_quoted(command));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(test::file_text(dir.path() / "learned_edge_table.csv") ==
              test::file_text(kSource / "tests/compare/golden/learned_edge_table.csv"));
  EXPECT_FALSE(fs::exists(dir.path() / "learned_edge_table.csv.tmp"));
}

}  // namespace
}  // namespace edgestamp
