// Issue 16, part 3: paths in a configuration are relative to its folder, not to the working
// directory; `--set KEY.PATH=VALUE` overrides any key, with the loader's own messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "file_text.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;
using test::shell_quoted;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// `edgestamp ARGUMENTS` run from `cwd`.
test::CliRun cli_in(const fs::path& cwd, const std::string& arguments) {
  const std::string command = "cd " + shell_quoted(cwd.string()) + " && exec " +
                              shell_quoted(EDGESTAMP_CLI_PATH) + " " + arguments;
  return test::run_cli("/bin/sh", "-c " + shell_quoted(command));
}

// A replay log of an axis turning one count every 10 ticks (1 kHz clock, 100 Hz samples).
std::string event_log() {
  std::string csv = "ticks,count\n";
  for (int k = 1; k <= 60; ++k) csv += std::to_string(10 * k - 5) + "," + std::to_string(k) + "\n";
  return csv;
}

// The `card:` block replaying `events` (written by event_log()); `events` is its third line.
std::string replay_card(const std::string& events) {
  return "card:\n  type: replay\n  events: " + events +
         "\n  clock_hz: 1000\n  rate_hz: 100\n  counts_per_rev: 400\n"
         "  counter_bits: 16\n  timestamp_bits: 16\n";
}

// A config in DIR/cfg naming a plugin, an event log, a card driver and a calibration table,
// all by relative paths; run from DIR/elsewhere, each must be found beside the config.
class ConfigPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.path() / "cfg/lib");
    fs::create_directories(dir_.path() / "cfg/logs");
    fs::create_directories(dir_.path() / "cfg/tables");
    fs::create_directories(dir_.path() / "cfg/drivers");
    fs::create_directories(dir_.path() / "elsewhere");
    fs::copy_file(EDGESTAMP_PLUGIN_PATH, dir_.path() / "cfg/lib/copy.so");
    fs::copy_file(EDGESTAMP_TEST_CARD_DRIVER, dir_.path() / "cfg/drivers/fixture.so");
    std::ofstream(dir_.path() / "cfg/logs/events.csv") << event_log();
  }
  std::string write(const std::string& yaml) const {
    const fs::path path = dir_.path() / "cfg/c.yaml";
    std::ofstream(path) << yaml;
    return path.string();
  }
  test::CliRun compare(const std::string& config, const std::string& more = "",
                       const std::string& out = "out") const {
    return cli_in(dir_.path() / "elsewhere", "compare " + shell_quoted(config) +
                                                 " --no-plots --out " +
                                                 shell_quoted((dir_.path() / out).string()) + more);
  }
  fs::path cfg() const { return dir_.path() / "cfg"; }

  test::TempDir dir_;
};

TEST_F(ConfigPaths, PluginEventsAndCalibrationFileResolveAgainstTheConfigsFolder) {
  const std::string config =
      write("plugin: lib/copy.so\nwarmup_s: 0\n" + replay_card("logs/events.csv") + R"(estimators:
  - {name: ts, type: time_stamping, calibrate: true, calibration_file: "tables/ts_{axis}.csv"}
)");
  const test::CliRun run = compare(config);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The report names the plugin it loaded: the copy beside the config, by its absolute path.
  EXPECT_NE(run.out.find((cfg() / "lib/copy.so").string()), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(cfg() / "tables/ts_default.csv")) << "the {axis} pattern is kept";
  EXPECT_FALSE(fs::exists(dir_.path() / "elsewhere/tables")) << "nothing relative to the cwd";
}

TEST_F(ConfigPaths, ACardDriverResolvesAgainstTheConfigsFolder) {
  const std::string config = write(R"(card:
  type: driver
  driver: drivers/fixture.so
  parameters: {samples: 200}
estimators:
  - {name: naive, type: naive_difference}
)");
  const test::CliRun run = compare(config);
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// A file that is not there is named by the path that was looked for: the resolved one.
TEST_F(ConfigPaths, AMissingFileIsNamedByItsResolvedPath) {
  const std::string config =
      write(replay_card("logs/missing.csv") + "estimators:\n  - {name: ts, type: time_stamping}\n");
  const test::CliRun run = compare(config);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find(config + ":3: card.events: " + (cfg() / "logs/missing.csv").string()),
            std::string::npos)
      << run.err;
  EXPECT_EQ(lines_of(run.err).size(), 1u) << run.err;
}

// dds.profiles_file too: the node reports the file it tried.
TEST_F(ConfigPaths, ADdsProfilesFileResolvesAgainstTheConfigsFolder) {
  const std::string config = write(R"(card:
  lines: 100
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: ts, type: time_stamping}
dds: {transport: xml, profiles_file: profiles/none.xml}
)");
  const test::CliRun run = cli_in(dir_.path() / "elsewhere", "echo " + shell_quoted(config));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find((cfg() / "profiles/none.xml").string()), std::string::npos) << run.err;
}

class ConfigOverrides : public ConfigPaths {
 protected:
  std::string simulated() const {
    return write(R"(warmup_s: 0.1
card:
  lines: 100
  duration_s: 0.5
  errors: {seed: 1}
  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, skip: 0}
)");
  }
};

TEST_F(ConfigOverrides, SetOverridesKeysByPathByNameAndByIndex) {
  const std::string config = simulated();
  const auto summary = [&](const std::string& sets, const std::string& out) {
    const test::CliRun run = compare(config, sets, out);
    EXPECT_EQ(run.exit_code, 0) << sets << "\n" << run.err;
    return test::file_text(dir_.path() / out / "summary.csv");
  };
  const std::string as_written = summary("", "plain");
  ASSERT_FALSE(as_written.empty());
  // The file's own value given again changes nothing; another seed is another encoder.
  EXPECT_EQ(summary(" --set card.errors.seed=1", "same"), as_written);
  EXPECT_NE(summary(" --set card.errors.seed=3", "seed3"), as_written);
  EXPECT_NE(
      summary(" --set 'card.profile={type: sine, amplitude_rad: 2, frequency_hz: 1}'", "profile"),
      as_written);
  // A list element by its name and by its index.
  summary(" --set estimators.ts.skip=2 --set 'estimators[0].name=diff'", "estimators");
  const std::string parameters = test::file_text(dir_.path() / "estimators/parameters.csv");
  EXPECT_NE(parameters.find(",ts,skip,2,"), std::string::npos) << parameters;
  EXPECT_NE(parameters.find(",diff,"), std::string::npos) << parameters;
  EXPECT_EQ(parameters.find(",naive,"), std::string::npos) << parameters;
  // The file itself is unchanged.
  EXPECT_NE(test::file_text(config).find("skip: 0"), std::string::npos);
}

// What the loader says about an overridden key names the --set, not a line of the file.
TEST_F(ConfigOverrides, AnOverriddenKeysErrorNamesTheSet) {
  const std::string config = simulated();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"card.lnes=500", "--set card.lnes=500: card.lnes: unknown key (known here: "},
      {"card.errors.seed=-1",
       "--set card.errors.seed=-1: card.errors.seed: '-1' is not an "
       "unsigned integer"},
      {"estimators.nope.skip=1",
       "--set 'estimators.nope.skip=1': estimators has no element named 'nope' (names: naive, "
       "ts)"},
      {"estimators[7].skip=1", "--set 'estimators[7].skip=1': estimators has elements [0] to [1]"},
      {"card.lines.x=1", "--set 'card.lines.x=1': card.lines is a single value, not a map"},
      {"card", "--set 'card': give KEY.PATH=VALUE"},
      {"card.profile=[1", "--set 'card.profile=[1': the value is not valid YAML"},
  };
  for (const auto& [set, expected] : cases) {
    SCOPED_TRACE(set);
    const test::CliRun run = compare(config, " --set " + shell_quoted(set));
    EXPECT_EQ(run.exit_code, 2) << run.err;
    const std::vector<std::string> lines = lines_of(run.err);
    ASSERT_EQ(lines.size(), 1u) << run.err;
    EXPECT_NE(lines[0].find("edgestamp: error: " + expected), std::string::npos) << lines[0];
  }
}

// Every command that reads a configuration takes --set.
TEST_F(ConfigOverrides, EveryCommandWithAConfigTakesSet) {
  const std::string config = simulated();
  for (const std::string command :
       {"card", "host", "run", "echo", "monitor", "record", "latency", "scale"}) {
    SCOPED_TRACE(command);
    const std::string out =
        command == "record" ? " --out " + shell_quoted((dir_.path() / "rec").string()) : "";
    const test::CliRun run =
        cli_in(dir_.path(), command + " " + shell_quoted(config) + out + " --set warmup=1");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("edgestamp: error: --set warmup=1: warmup: unknown key"),
              std::string::npos)
        << run.err;
  }
}

// latency and scale run the embedded demo config when given none: --set applies to it too.
TEST_F(ConfigOverrides, LatencyAndScaleApplySetToTheEmbeddedDemoConfig) {
  for (const std::string command : {"latency", "scale"}) {
    SCOPED_TRACE(command);
    const test::CliRun run = cli_in(dir_.path(), command + " --set card.lnes=500");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("edgestamp: error: --set card.lnes=500: card.lnes: unknown key"),
              std::string::npos)
        << run.err;
  }
}

// A path given by --set is the command line's: relative to the working directory.
TEST_F(ConfigOverrides, APathGivenBySetIsRelativeToTheWorkingDirectory) {
  const std::string config = simulated();
  const test::CliRun run = compare(config,
                                   " --set estimators.ts.calibrate=true --set "
                                   "estimators.ts.calibration_file=table.csv");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_.path() / "elsewhere/table.csv"));
  EXPECT_FALSE(fs::exists(cfg() / "table.csv"));
}

}  // namespace
}  // namespace edgestamp
