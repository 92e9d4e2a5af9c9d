// Issue 6, "Bad input", configuration and files: every mistake in a config or in a file it
// names is refused before anything runs, with exit code 2 and one line on stderr that names
// the file, the line and the key (for a CSV: the file, the line and the column). Run through
// the CLI, so what is checked is exactly what a user sees.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>
#include <vector>

#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::shell_quoted;

// A valid config, one key per line, so each case can break one line and name it.
std::string config(const std::string& card_extra = "",
                   const std::string& estimator = "{name: ts, type: time_stamping}",
                   const std::string& root_extra = "") {
  return "card:\n"                                                       // 1
         "  lines: 100\n"                                                // 2
         "  duration_s: 0.05\n"                                          // 3
         "  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"  // 4
         + card_extra +                                                  // 5...
         "estimators:\n"
         "  - " +
         estimator + "\n" + root_extra;
}

class BadInputConfig : public ::testing::Test {
 protected:
  // `edgestamp compare` on `yaml`; expects exit code 2 and one error line containing every
  // part, where "@" stands for the config's path and "%" for the temp directory.
  void expect_refused(const std::string& yaml, std::vector<std::string> parts) {
    const std::string path = dir_.write("my.yaml", yaml);
    const test::CliRun run =
        test::run_cli(EDGESTAMP_CLI_PATH, "compare --no-plots --out " +
                                              shell_quoted((dir_.path() / "out").string()) + " " +
                                              shell_quoted(path));
    EXPECT_EQ(run.exit_code, 2) << yaml << "\nstderr: " << run.err;
    const std::string prefix = "edgestamp: error: ";
    EXPECT_EQ(run.err.rfind(prefix, 0), 0u) << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "not one line: " << run.err;
    for (std::string part : parts) {
      for (std::size_t at; (at = part.find('@')) != std::string::npos;) part.replace(at, 1, path);
      for (std::size_t at; (at = part.find('%')) != std::string::npos;) {
        part.replace(at, 1, dir_.path().string());
      }
      EXPECT_NE(run.err.find(part), std::string::npos)
          << "'" << part << "' not in: " << run.err << "config:\n"
          << yaml;
    }
  }

  // A replay card reading `csv` as its event log (the log's path is %/events.csv).
  std::string replay_config(const std::string& csv) {
    dir_.write("events.csv", csv);
    return "card:\n"
           "  type: replay\n"
           "  events: " +
           (dir_.path() / "events.csv").string() +
           "\n"  // 3
           "  clock_hz: 1000\n"
           "  rate_hz: 100\n"
           "  counts_per_rev: 400\n"
           "  counter_bits: 16\n"
           "  timestamp_bits: 16\n"
           "estimators:\n"
           "  - {name: ts, type: time_stamping}\n";
  }

  test::TempDir dir_;
};

TEST_F(BadInputConfig, MalformedYamlNamesFileLineAndColumn) {
  expect_refused("card:\n  lines: [100\n", {"@:3:", "invalid YAML"});
  expect_refused("card:\n  lines: 100\n duration_s: 3\n", {"@:3:", "invalid YAML"});
  expect_refused("card: {lines: 100\nestimators: []\n", {"@:", "invalid YAML"});
  expect_refused("card:\n  lines: 100\n  - 5\n", {"@:3:", "invalid YAML"});
  expect_refused("card:\n\tlines: 100\n", {"@:2:", "invalid YAML"});
}

TEST_F(BadInputConfig, AnEmptyOrScalarConfigIsRefused) {
  expect_refused("", {"@", "the configuration must be a map of keys"});
  expect_refused("just text\n", {"@:1:", "the configuration must be a map of keys"});
}

TEST_F(BadInputConfig, DuplicateKeysAreRefusedNamingTheSecond) {
  // YAML forbids them; yaml-cpp keeps the first silently, so the user's later value is lost.
  expect_refused(config("  lines: 500\n"), {"@:5:", "card.lines", "given twice"});
}

TEST_F(BadInputConfig, UnknownKeysNameTheKeyPathAndTheKnownKeys) {
  expect_refused(config("", "{name: ts, type: time_stamping}", "colour: blue\n"),
                 {"@:7: colour: unknown key (known here:"});
  expect_refused(config("  rate: 1000\n"), {"@:5: card.rate: unknown key", "rate_hz"});
  expect_refused(
      "card:\n  profile: {type: sine, amplitud: 1, frequency_hz: 1}\n"
      "estimators:\n  - {name: ts, type: time_stamping}\n",
      {"@:2: card.profile.amplitud: unknown key", "amplitude_rad"});
  expect_refused(config("  errors: {cycle: 3}\n"), {"@:5: card.errors.cycle: unknown key"});
  // An estimator's keys are its strategy's parameters: the plugin names the known ones.
  expect_refused(config("", "{name: ts, type: time_stamping, sigma: 3}"),
                 {"@:6: estimator 'ts' (time_stamping): unknown key 'sigma'", "skip"});
}

// Found by fuzz_yaml_config: a sweep path through a key that does not exist threw
// YAML::InvalidNode (not an Error: the process terminated).
TEST_F(BadInputConfig, ASweepThroughAMissingKeyNamesTheUnknownKey) {
  expect_refused(config("", "{name: ts, type: time_stamping}",
                        "sweep:\n  card.fifo_depthx.ts.skip: [4, 64]\n"),
                 {"@", "card.fifo_depthx: unknown key"});
}

TEST_F(BadInputConfig, WrongTypesNameTheKeyAndTheValue) {
  expect_refused(config("  rate_hz: fast\n"), {"@:5: card.rate_hz: 'fast' is not a finite number"});
  expect_refused(config("  fifo_depth: 2.5\n"), {"@:5: card.fifo_depth: '2.5' is not an integer"});
  expect_refused(config("  rate_hz: [1000]\n"),
                 {"@:5: card.rate_hz: expected a single value, not a list or map"});
  expect_refused(config("  errors: 3\n"), {"@:5: card.errors:", "map"});
  expect_refused(config("  counter_bits: 24\n"),
                 {"@:5: card.counter_bits: '24' is not one of: 16, 32, 64"});
  expect_refused(config("  errors: {seed: -1}\n"),
                 {"@:5: card.errors.seed: '-1' is not an unsigned integer"});
  expect_refused("card:\n  profile: sine\nestimators:\n  - {name: ts, type: time_stamping}\n",
                 {"@:2: card.profile:", "map"});
  expect_refused(config("", "{name: ts, type: time_stamping, events: five}"),
                 {"@:6: estimator 'ts' (time_stamping): key 'events' = 'five'"});
  expect_refused(
      "card:\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: 1}\n"
      "estimators: {name: ts}\n",
      {"@:3: estimators: expected a list"});
}

TEST_F(BadInputConfig, NanInfiniteZeroAndNegativeRatesAreRefused) {
  expect_refused(config("  rate_hz: .nan\n"), {"@:5: card.rate_hz: '.nan' is not a finite number"});
  expect_refused(config("  rate_hz: nan\n"), {"@:5: card.rate_hz: 'nan' is not a finite number"});
  expect_refused(config("  clock_hz: .inf\n"),
                 {"@:5: card.clock_hz: '.inf' is not a finite number"});
  expect_refused(config("  rate_hz: -1000\n"), {"@:5: card.rate_hz: -1000 must be > 0"});
  expect_refused(config("  rate_hz: 0\n"), {"@:5: card.rate_hz: 0 must be > 0"});
  expect_refused(config("  clock_hz: -20e6\n"), {"@:5: card.clock_hz: -2e+07 must be > 0"});
  expect_refused(config("  rate_hz: 3000\n"),
                 {"@:2: card: card.clock_hz / card.rate_hz", "whole number"});
  // Found by fuzz_yaml_config: a double to int64 conversion out of range.
  expect_refused(config("  clock_hz: 50e61\n"),
                 {"@:5: card.clock_hz / card.rate_hz = 5e+59 clock ticks", "at most 2^53"});
  expect_refused(
      "card:\n  profile: {type: sine, amplitude_rad: 1, frequency_hz: -1}\n"
      "estimators:\n  - {name: ts, type: time_stamping}\n",
      {"@:2: card.profile.frequency_hz:", "must be > 0"});
}

TEST_F(BadInputConfig, EventsNotAboveOrderAreRefusedWithTheAllowedRange) {
  expect_refused(config("", "{name: ts, type: time_stamping, events: 2, order: 2}"),
                 {"@:6: estimator 'ts' (time_stamping): key 'events' = 2 is out of range; "
                  "allowed: [3, 64]"});
  expect_refused(config("", "{name: ts, type: time_stamping, events: 3, order: 3}"),
                 {"@:6:", "key 'events' = 3 is out of range; allowed: [4, 64]"});
  expect_refused(config("", "{name: ts, type: time_stamping, order: 5}"),
                 {"@:6:", "key 'order' = 5 is out of range; allowed: [1, 4]"});
}

TEST_F(BadInputConfig, OutOfRangeSkipIsRefusedWithTheAllowedRange) {
  expect_refused(config("", "{name: ts, type: time_stamping, skip: -1}"),
                 {"@:6: estimator 'ts' (time_stamping): key 'skip' = -1 is out of range; "
                  "allowed: [0, 1000000]"});
  expect_refused(config("", "{name: ts, type: time_stamping, skip: 1000001}"),
                 {"@:6:", "key 'skip' = 1000001 is out of range"});
  expect_refused(config("", "{name: ts, type: time_stamping, skip: 1.5}"),
                 {"@:6:", "key 'skip' = '1.5'"});
  expect_refused(config("  hardware_skip: {skip: -2}\n"),
                 {"@:5: card.hardware_skip.skip: -2 is out of range [0, 1000000]"});
}

TEST_F(BadInputConfig, UnknownStrategyListsWhatThePluginOffers) {
  expect_refused(
      config("", "{name: k, type: kalman}"),
      {"@:6: estimator 'k': unknown strategy 'kalman'", "naive_difference", "time_stamping"});
  expect_refused(config("", "{name: k}"), {"@:6: estimators[0].type: missing (required)"});
}

TEST_F(BadInputConfig, AMissingPluginNamesTheConfigKeyAndThePath) {
  expect_refused(config("", "{name: ts, type: time_stamping}", "plugin: /nonexistent/libx.so\n"),
                 {"@:7: plugin: ", "'/nonexistent/libx.so': no such file"});
  // On the command line there is no config line to name, only the option and the path.
  const test::CliRun run =
      test::run_cli(EDGESTAMP_CLI_PATH, "compare --no-plots --plugin /nonexistent/liby.so --out " +
                                            shell_quoted((dir_.path() / "out").string()) + " " +
                                            shell_quoted(dir_.write("ok.yaml", config())));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("plugin '/nonexistent/liby.so': no such file"), std::string::npos)
      << run.err;
}

TEST_F(BadInputConfig, AWrongPluginNamesTheConfigKeyAndWhatIsWrong) {
  expect_refused(config("", "{name: ts, type: time_stamping}",
                        std::string("plugin: ") + EDGESTAMP_TEST_NOT_A_PLUGIN + "\n"),
                 {"@:7: plugin: ", EDGESTAMP_TEST_NOT_A_PLUGIN, "no symbol 'edgestamp_plugin_v2'"});
  expect_refused(config("", "{name: ts, type: time_stamping}",
                        std::string("plugin: ") + EDGESTAMP_TEST_WRONG_ABI + "\n"),
                 {"@:7: plugin: ", "was built for edgestamp ABI"});
  const std::string text = dir_.write("text.so", "not a shared library\n");
  expect_refused(config("", "{name: ts, type: time_stamping}", "plugin: " + text + "\n"),
                 {"@:7: plugin: ", "not a loadable shared library"});
}

TEST_F(BadInputConfig, AReplayLogWithABadHeaderNamesFileAndLine) {
  expect_refused(replay_config("tick,count\n1,2\n"),
                 {"@:3: card.events: ",
                  "%/events.csv:1: header is 'tick,count', expected "
                  "'ticks,count'"});
  expect_refused(replay_config("\xef\xbb\xbfticks,count\n1,2\n"),
                 {"%/events.csv:1: header is '\\xef\\xbb\\xbfticks,count'"});
}

TEST_F(BadInputConfig, AReplayLogWithANonNumericFieldNamesLineAndColumn) {
  expect_refused(
      replay_config("ticks,count\n1,2\n5,abc\n"),
      {"@:3: card.events: ", "%/events.csv:3: ", "'abc' is not an unsigned integer", "count"});
  expect_refused(replay_config("ticks,count\n1,2\n-5,3\n"),
                 {"%/events.csv:3: ", "'-5' is not an unsigned integer", "ticks"});
  expect_refused(replay_config("ticks,count\n1,2\n5,70000\n"),
                 {"%/events.csv:3: field 'count' = 70000 does not fit in 16 bits"});
}

TEST_F(BadInputConfig, AReplayLogWithATruncatedLastLineNamesIt) {
  expect_refused(replay_config("ticks,count\n1,2\n5,3\n7"),
                 {"@:3: card.events: ",
                  "%/events.csv:4: last line is truncated (no newline and fewer fields)"});
  expect_refused(replay_config("ticks,count\n1,2\n5,3\n7,"),
                 {"%/events.csv:4: last line is truncated (no newline, last field empty)"});
}

TEST_F(BadInputConfig, AnEmptyReplayLogIsRefused) {
  expect_refused(replay_config(""), {"@:3: card.events: ", "%/events.csv: file is empty"});
  expect_refused(replay_config("ticks,count\n"), {"%/events.csv: no events", "card.samples"});
}

TEST_F(BadInputConfig, AMissingReplayLogNamesTheKeyAndThePath) {
  std::string yaml = replay_config("");
  yaml.replace(yaml.find("events.csv"), 10, "nothing.csv");
  expect_refused(yaml, {"@:3: card.events: ", "%/nothing.csv: cannot open"});
}

// Issue 14 item 2: a scenario `..` wrote its traces into the parent of --out (here the temp
// directory itself), an estimator `reference` lost its trace to the reference's.
TEST_F(BadInputConfig, OutputNamesThatEscapeOrClobberOutAreRefused) {
  expect_refused(config("", "{name: ts, type: time_stamping}", "scenarios:\n  - {name: '..'}\n"),
                 {"@:8: scenarios[0].name: '..' is not a file name"});
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "ts.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "out"));
  expect_refused(config("", "{name: reference, type: time_stamping}"),
                 {"@:6: estimators[0].name: 'reference' would write its trace to reference.csv"});
  // A newline in a name is shown escaped: the error stays one line.
  expect_refused(config("", "{name: \"a\\nb\", type: time_stamping}"),
                 {"@:6: estimators[0].name: 'a\\x0ab' may only use"});
}

// Issue 14 item 4: refused before anything runs, exit 2, with the limit in the message.
TEST_F(BadInputConfig, RunsBeyondTheResourceLimitsAreRefusedUpFront) {
  std::string yaml = config();
  yaml.replace(yaml.find("0.05"), 4, "1e9");
  expect_refused(yaml, {"@:3: card.duration_s: 1e+09 s at 1000 Hz is 1e+12 samples; compare "
                        "keeps every sample in memory",
                        "at most 2 GiB"});
  yaml.replace(yaml.find("1e9"), 3, "1e300");  // ran 0 samples with exit 0
  expect_refused(yaml, {"@:3: card.duration_s: 1e+300 s at 1000 Hz is 1e+303 samples"});
  // A FIFO as the event log blocked the open forever.
  yaml = replay_config("");
  const std::filesystem::path events = dir_.path() / "events.csv";
  std::filesystem::remove(events);
  ASSERT_EQ(::mkfifo(events.c_str(), 0600), 0);
  expect_refused(yaml, {"@:3: card.events: ", "%/events.csv: is a FIFO, not a regular file"});
}

}  // namespace
}  // namespace edgestamp
