// Issue 16, part 3: the command-line conventions every subcommand keeps. `--version` and
// `version`; exit codes 0 (success, --help), 2 (every usage or configuration error: one
// line), 1 (a failure while the command ran); the host's periodic statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/card_abi.h"
#include "edgestamp/plugin_abi.h"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::shell_quoted;

test::CliRun cli(const std::string& arguments) {
  return test::run_cli(EDGESTAMP_CLI_PATH, arguments);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// True when `text` is `prefix` followed by MAJOR.MINOR.PATCH (digits only): plain parsing,
// since std::regex trips g++ 12's false -Wmaybe-uninitialized in the sanitizer build.
bool is_prefixed_version(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) != 0) return false;
  int parts = 0;
  std::size_t i = prefix.size();
  while (i < text.size()) {
    const std::size_t start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    if (i == start) return false;
    ++parts;
    if (i == text.size()) break;
    if (text[i] != '.' || parts == 3) return false;
    ++i;
    if (i == text.size()) return false;
  }
  return parts == 3;
}

std::vector<std::string> error_lines(const std::string& err) {
  std::vector<std::string> errors;
  for (const std::string& line : lines_of(err)) {
    if (line.rfind("edgestamp: error: ", 0) == 0) errors.push_back(line);
  }
  return errors;
}

// Every subcommand of `edgestamp --help`.
const std::vector<std::string> kCommands = {"compare", "plugins", "card",    "host",
                                            "run",     "echo",    "monitor", "record",
                                            "latency", "scale",   "demo",    "version"};

TEST(CliConventions, VersionFlagAndCommandPrintTheVersionsAndExitZero) {
  const test::CliRun flag = cli("--version");
  EXPECT_EQ(flag.exit_code, 0) << flag.err;
  EXPECT_EQ(flag.err, "");
  const std::vector<std::string> lines = lines_of(flag.out);
  ASSERT_EQ(lines.size(), 4u) << flag.out;
  EXPECT_TRUE(is_prefixed_version(lines[0], "edgestamp ")) << lines[0];
  EXPECT_EQ(lines[1], "plugin ABI " + std::to_string(EDGESTAMP_ABI_VERSION));
  EXPECT_EQ(lines[2], "card driver ABI " + std::to_string(EDGESTAMP_CARD_ABI_VERSION));
  EXPECT_TRUE(is_prefixed_version(lines[3], "Fast DDS ") && lines[3].rfind("Fast DDS 2.", 0) == 0)
      << lines[3];
  const test::CliRun command = cli("version");
  EXPECT_EQ(command.exit_code, 0) << command.err;
  EXPECT_EQ(command.out, flag.out) << "the subcommand prints what the flag prints";
  EXPECT_EQ(command.err, "");
}

TEST(CliConventions, HelpExitsZeroForEverySubcommand) {
  for (const std::string& command : kCommands) {
    SCOPED_TRACE(command);
    const test::CliRun run = cli(command + " --help");
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.out.find("Usage"), std::string::npos) << run.out;
  }
  EXPECT_EQ(cli("--help").exit_code, 0);
}

// CLI11 returned its own codes here (109 for an unknown option, 106 for a missing one) and
// two lines: now one line and 2, as for any other usage error.
TEST(CliConventions, AnUnknownOptionExitsTwoWithOneLineForEverySubcommand) {
  for (const std::string& command : kCommands) {
    SCOPED_TRACE(command);
    // The required arguments given (a file that is never read: the option is refused first),
    // so that the unknown option is what is reported.
    const bool needs_config = command == "compare" || command == "card" || command == "host" ||
                              command == "run" || command == "record";
    const std::string required = std::string(needs_config ? " /nonexistent.yaml" : "") +
                                 (command == "record" ? " --out /nonexistent" : "");
    const test::CliRun run = cli(command + required + " --no-such-option");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    const std::vector<std::string> lines = lines_of(run.err);
    ASSERT_EQ(lines.size(), 1u) << run.err;
    EXPECT_EQ(lines[0].rfind("edgestamp: error: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find("--no-such-option"), std::string::npos) << lines[0];
  }
  const test::CliRun none = cli("");
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_EQ(error_lines(none.err).size(), 1u) << none.err;
  const test::CliRun missing = cli("compare");  // its config is required
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_EQ(lines_of(missing.err).size(), 1u) << missing.err;
}

// A config with a misspelt key, given to every command that reads one; the commands without
// a config get a bad value or file instead. Each: exit 2 and one line naming the key.
TEST(CliConventions, ABadConfigOrValueExitsTwoForEveryCommand) {
  const test::TempDir dir;
  // A misspelt top-level key: every reader of the file gets that far.
  const std::string config = dir.write("bad.yaml", R"(warmup: 1
card:
  lines: 100
  duration_s: 0.1
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: ts, type: time_stamping}
)");
  const std::string quoted = shell_quoted(config);
  const std::string out = shell_quoted((dir.path() / "rec").string());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"compare " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"card " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"host " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"run " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"echo " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"monitor " + quoted, "bad.yaml:1: warmup: unknown key"},
      {"record " + quoted + " --out " + out, "bad.yaml:1: warmup: unknown key"},
      {"latency " + quoted, "warmup: unknown key"},
      {"scale " + quoted, "warmup: unknown key"},
      {"plugins " + quoted, "bad.yaml"},
      {"demo --amplitude nan", "--amplitude"},
      {"version extra", "extra"},
  };
  for (const auto& [arguments, expected] : cases) {
    SCOPED_TRACE(arguments);
    const test::CliRun run = cli(arguments);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    const std::vector<std::string> errors = error_lines(run.err);
    ASSERT_EQ(errors.size(), 1u) << run.err;
    EXPECT_NE(errors[0].find(expected), std::string::npos) << errors[0];
  }
}

std::string failing_driver_config(const test::TempDir& dir) {
  return dir.write("fails.yaml",
                   std::string("card:\n  type: driver\n  driver: ") + EDGESTAMP_TEST_CARD_DRIVER +
                       "\n  parameters: {mode: read_error, bad_sample: 2}\n"
                       "  duration_s: 1\n"
                       "estimators:\n  - {name: ts, type: time_stamping}\n"
                       "dds: {domain_id: " +
                       std::to_string(test::unique_domain_id()) + ", transport: intraprocess}\n");
}

// The config was fine; the card's driver failed while it ran: exit 1, one line, the driver's.
TEST(CliConventions, ACardDriversReadFailureExitsOne) {
  const test::TempDir dir;
  const std::string config = shell_quoted(failing_driver_config(dir));
  for (const std::string command : {"card", "run", "compare"}) {
    SCOPED_TRACE(command);
    const test::CliRun run =
        cli(command + " " + config +
            (command == "compare" ? " --no-plots --out " + shell_quoted(dir.path() / "out") : ""));
    EXPECT_EQ(run.exit_code, 1) << run.err;
    const std::vector<std::string> errors = error_lines(run.err);
    ASSERT_EQ(errors.size(), 1u) << run.err;
    EXPECT_NE(errors[0].find("read failed: encoder cable unplugged"), std::string::npos)
        << errors[0];
  }
}

// compare's results cannot be written (a file-size limit: the disk is as good as full):
// exit 1, not 2, since nothing about the command was wrong.
TEST(CliConventions, ACompareWhoseResultsCannotBeWrittenExitsOne) {
  const test::TempDir dir;
  const std::string config = dir.write("ok.yaml", R"(card:
  lines: 100
  duration_s: 2
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: ts, type: time_stamping}
)");
  // SIGXFSZ ignored (inherited through exec), so the write fails with EFBIG instead.
  const std::string command =
      "trap '' XFSZ; ulimit -f 4; exec " + shell_quoted(EDGESTAMP_CLI_PATH) + " compare " +
      shell_quoted(config) + " --no-plots --out " + shell_quoted(dir.path() / "out");
  const test::CliRun run = test::run_cli("/bin/sh", "-c " + shell_quoted(command));
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_EQ(error_lines(run.err).size(), 1u) << run.err;
}

// --stats-every S: the host's statistics line every S seconds while it runs, and at exit.
TEST(CliConventions, TheHostPrintsItsStatisticsPeriodically) {
  const test::TempDir dir;
  const std::string config =
      dir.write("host.yaml",
                "card:\n  lines: 100\n  profile: {type: sine, amplitude_rad: 1, "
                "frequency_hz: 1}\nestimators:\n  - {name: ts, type: time_stamping}\n"
                "dds: {domain_id: " +
                    std::to_string(test::unique_domain_id()) + ", transport: intraprocess}\n");
  const test::CliRun run = cli("host " + shell_quoted(config) + " --seconds 1.3 --stats-every 0.4");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> lines = lines_of(run.err);
  const auto stats = std::count_if(lines.begin(), lines.end(), [](const std::string& line) {
    return line.rfind("host: 0 batches, 0 estimates", 0) == 0;
  });
  // At 0.4, 0.8 and 1.2 s, and at exit (the last periodic one may miss a loaded machine's
  // deadline; two of them and the final one may not).
  EXPECT_GE(stats, 3) << run.err;
  EXPECT_LE(stats, 4) << run.err;
  const test::CliRun refused = cli("host " + shell_quoted(config) + " --stats-every 0");
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
}

}  // namespace
}  // namespace edgestamp
