// Per-estimator `plugin: PATH` (issue 15): one run ranks estimators of several plugins, each
// file is loaded once, a bad plugin is the config's one-line error at its key, and the report
// says which plugin made which estimator. A copy of the built-in plugin at another path stands
// in for a user's plugin: the same strategies, a different library.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dds_test_config.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_report.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/error.hpp"
#include "expect_error.hpp"
#include "file_text.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

const std::string kCard = R"(
card:
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 0.3
  profile: {type: sine, frequency_hz: 1, amplitude_rad: pi/2}
)";

// A folder with a copy of the built-in plugin (copy/libcopy.so) and configs written into it.
class EstimatorPlugins : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.path() / "copy");
    fs::copy_file(EDGESTAMP_PLUGIN_PATH, copy_path());
  }
  fs::path copy_path() const { return dir_.path() / "copy" / "libcopy.so"; }
  std::string write(const std::string& yaml) const { return dir_.write("cfg.yaml", yaml); }
  CompareConfig load(const std::string& yaml) const {
    return load_compare_config(ConfigNode::load_file(write(yaml)));
  }

  test::TempDir dir_;
};

TEST_F(EstimatorPlugins, OneRunTakesEachEstimatorFromItsOwnPlugin) {
  // Relative to the config's folder, not the working directory (the test runs elsewhere).
  const CompareConfig config = load(kCard + R"(
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts, type: time_stamping, skip: 3}
  - {name: ts_copy, type: time_stamping, skip: 3, plugin: copy/libcopy.so}
)");
  const auto builtin = PluginLibrary::open_shared(EDGESTAMP_PLUGIN_PATH);
  const ScenarioRun run = run_scenario(config.scenarios.at(0), config, *builtin);
  ASSERT_EQ(run.estimators.size(), 3u);
  EXPECT_EQ(run.estimators[0].plugin, builtin.get());
  EXPECT_EQ(run.estimators[1].plugin, builtin.get());
  ASSERT_NE(run.estimators[2].plugin, nullptr);
  EXPECT_NE(run.estimators[2].plugin, builtin.get());
  EXPECT_EQ(run.estimators[2].plugin->path(), copy_path().string());
  // The same strategy from the other library: the same numbers, bit for bit.
  const auto& ts = run.estimators[1].estimates;
  const auto& copy = run.estimators[2].estimates;
  ASSERT_EQ(ts.size(), copy.size());
  ASSERT_GT(ts.size(), 100u);
  for (std::size_t k = 0; k < ts.size(); ++k) {
    ASSERT_EQ(ts[k].velocity, copy[k].velocity) << k;
    ASSERT_EQ(ts[k].status, copy[k].status) << k;
  }
}

TEST_F(EstimatorPlugins, EachFileIsLoadedOnceWhateverItsPathSays) {
  fs::create_directories(dir_.path() / "other");
  const CompareConfig config = load(kCard + R"(
estimators:
  - {name: a, type: naive_difference, plugin: copy/libcopy.so}
  - {name: b, type: naive_difference, plugin: ./other/../copy/libcopy.so}
  - {name: c, type: naive_difference, plugin: )" +
                                    std::string(EDGESTAMP_PLUGIN_PATH) + "}\n");
  ASSERT_EQ(config.estimators.size(), 3u);
  ASSERT_TRUE(config.estimators[0].plugin);
  EXPECT_EQ(config.estimators[0].plugin.get(), config.estimators[1].plugin.get());
  // The command's own plugin, opened the way the CLI opens it, is the same library as an
  // estimator's `plugin:` naming that file.
  EXPECT_EQ(PluginLibrary::open_shared(EDGESTAMP_PLUGIN_PATH).get(),
            config.estimators[2].plugin.get());
  EXPECT_NE(config.estimators[0].plugin.get(), config.estimators[2].plugin.get());
}

TEST_F(EstimatorPlugins, SweepVariantsKeepTheirPluginAndThePluginIsNotSwept) {
  const CompareConfig config = load(kCard + R"(
estimators:
  - {name: ts, type: time_stamping, plugin: copy/libcopy.so}
sweep:
  estimators.ts.skip: [0, 3]
)");
  ASSERT_EQ(config.estimators.size(), 2u);
  for (const EstimatorEntry& e : config.estimators) {
    ASSERT_TRUE(e.plugin) << e.spec.name;
    EXPECT_EQ(e.plugin->path(), copy_path().string());
  }
  const std::string path = write(kCard + R"(
estimators:
  - {name: ts, type: time_stamping, plugin: copy/libcopy.so}
sweep:
  estimators.ts.plugin: [copy/libcopy.so]
)");
  test::expect_error([&] { load_compare_config(ConfigNode::load_file(path)); },
                     {path + ":12: sweep.estimators.ts.plugin: ",
                      "'plugin' names the estimator; only its parameters vary"});
}

struct BadPlugin {
  const char* name;
  std::string plugin;  // as written in the config
  std::string type;
  std::string message;  // what follows "cfg.yaml:LINE: estimators[1].plugin: "
  friend void PrintTo(const BadPlugin& bad, std::ostream* out) { *out << bad.name; }
};

class EstimatorPluginErrors : public EstimatorPlugins,
                              public ::testing::WithParamInterface<BadPlugin> {};

TEST_P(EstimatorPluginErrors, AreOneLineNamingFileLineAndKey) {
  const BadPlugin& bad = GetParam();
  std::string plugin = bad.plugin;
  std::string message = bad.message;
  for (std::string* text : {&plugin, &message}) {
    for (auto at = text->find("DIR"); at != std::string::npos; at = text->find("DIR")) {
      text->replace(at, 3, dir_.path().string());
    }
  }
  const std::string path = write(kCard + R"(
estimators:
  - {name: naive, type: naive_difference}
  - name: mine
    type: )" + bad.type + R"(
    plugin: ")" + plugin + R"("
)");
  const std::string prefix = path + ":13: estimators[1].plugin: ";
  bool config_error = false;
  const std::string what = test::error_message([&] {
    try {
      load_compare_config(ConfigNode::load_file(path));
    } catch (const ConfigError&) {
      config_error = true;  // exit 2, and no second location added by a caller
      throw;
    }
  });
  EXPECT_TRUE(config_error) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
  EXPECT_NE(what.find(message), std::string::npos) << what << "\n  expected: " << message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EstimatorPluginErrors,
    ::testing::Values(BadPlugin{"Missing", "missing/libnone.so", "naive_difference",
                                "plugin 'DIR/missing/libnone.so': no such file"},
                      BadPlugin{"NotAPlugin", EDGESTAMP_TEST_NOT_A_PLUGIN, "naive_difference",
                                "no symbol 'edgestamp_plugin_v2': not an edgestamp plugin"},
                      BadPlugin{"OtherAbi", EDGESTAMP_TEST_WRONG_ABI, "future_strategy",
                                "was built for edgestamp ABI 999, this host speaks ABI 2"},
                      BadPlugin{
                          "UnknownStrategy", "copy/libcopy.so", "moving_average",
                          "'DIR/copy/libcopy.so' has no strategy 'moving_average' (the type of "
                          "estimator 'mine'; it offers: "},
                      BadPlugin{"Empty", "", "naive_difference", "must not be empty"},
                      BadPlugin{"ADirectory", "copy", "naive_difference", "is a directory"}),
    [](const ::testing::TestParamInfo<BadPlugin>& param) { return std::string(param.param.name); });

TEST_F(EstimatorPlugins, AnAxisOwnListNamesItsKeyInTheRuntimeConfig) {
  const std::string path = write(kCard + R"(
estimators:
  - {name: naive, type: naive_difference}
axes:
  - id: 0
  - id: 1
    estimators:
      - {name: ts, type: time_stamping, plugin: copy/libcopy.so}
      - {name: bad, type: time_stamping, plugin: copy/libnone.so}
)");
  test::expect_error(
      [&] { load_runtime_config(ConfigNode::load_file(path)); },
      {path + ":16: axes[1].estimators[1].plugin: plugin '", "libnone.so", "no such file"});
}

// type: recommended runs what the README recommends, which changes as the defaults improve:
// parameters.csv says what it resolved to (issue 17).
TEST_F(EstimatorPlugins, ParametersCsvNamesWhatAnAliasResolvedTo) {
  const CompareConfig config = load(kCard + R"(
estimators:
  - {name: best, type: recommended}
scenarios:
  - {name: fast, card: {profile: {frequency_hz: 2}}}
)");
  const auto builtin = PluginLibrary::open_shared(EDGESTAMP_PLUGIN_PATH);
  EXPECT_EQ(builtin->alias_target("recommended"), "edge_kalman");
  EXPECT_EQ(builtin->alias_target("edge_kalman"), "");
  EXPECT_EQ(builtin->alias_target("no_such_strategy"), "");
  const std::vector<ScenarioRun> runs{run_scenario(config.scenarios.at(0), config, *builtin)};
  const fs::path out = dir_.path() / "out";
  write_results(out.string(), config, runs);
  const std::string builtin_path = EDGESTAMP_PLUGIN_PATH;
  EXPECT_EQ(test::file_text(out / "parameters.csv"),
            "scenario,estimator,key,value,plugin\n"
            "fast,,frequency_hz,2,\n"
            "fast,best,strategy,recommended," +
                builtin_path + "\nfast,best,resolves_to,edge_kalman," + builtin_path + "\n");
}

TEST_F(EstimatorPlugins, ParametersCsvEndsWithThePluginOfEachEstimator) {
  const CompareConfig config = load(kCard + R"(
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts_copy, type: time_stamping, skip: 3, plugin: copy/libcopy.so}
scenarios:
  - {name: fast, card: {profile: {frequency_hz: 2}}}
)");
  const auto builtin = PluginLibrary::open_shared(EDGESTAMP_PLUGIN_PATH);
  const std::vector<ScenarioRun> runs{run_scenario(config.scenarios.at(0), config, *builtin)};
  const fs::path out = dir_.path() / "out";
  write_results(out.string(), config, runs);
  const std::string builtin_path = EDGESTAMP_PLUGIN_PATH;
  const std::string version = builtin->descriptor().plugin_version;
  EXPECT_EQ(test::file_text(out / "parameters.csv"),
            "scenario,estimator,key,value,plugin\n"
            "fast,,frequency_hz,2,\n"
            "fast,naive,strategy,naive_difference," +
                builtin_path + "\nfast,ts_copy,strategy,time_stamping," + copy_path().string() +
                "\nfast,ts_copy,skip,3," + copy_path().string() + "\n");
  std::FILE* text = std::tmpfile();
  ASSERT_NE(text, nullptr);
  print_plugins(text, config, runs);
  std::rewind(text);
  char buffer[4096] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, text);
  std::fclose(text);
  EXPECT_EQ(std::string(buffer, n), "Estimators by plugin\n  " + builtin_path +
                                        " (edgestamp_estimators " + version + "): naive\n  " +
                                        copy_path().string() + " (edgestamp_estimators " + version +
                                        "): ts_copy\n");
}

// `run` (card and host in one process): the host names each estimator's plugin at start and
// exit, and estimates every batch with both.
TEST_F(EstimatorPlugins, TheHostNamesThePluginOfEachEstimator) {
  const std::string path = write(kCard + R"(
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts_copy, type: time_stamping, skip: 3, plugin: copy/libcopy.so}
dds: {domain_id: )" + std::to_string(test::unique_domain_id()) +
                                 R"(, transport: intraprocess}
)");
  const test::CliRun run =
      test::run_cli(EDGESTAMP_CLI_PATH, "run " + test::shell_quoted(path) + " --plugin " +
                                            test::shell_quoted(EDGESTAMP_PLUGIN_PATH));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::vector<std::string> plugin_lines;
  std::istringstream lines(run.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("host: plugin ", 0) == 0) plugin_lines.push_back(line);
  }
  const std::string version =
      PluginLibrary::open_shared(EDGESTAMP_PLUGIN_PATH)->descriptor().plugin_version;
  const std::string builtin = "host: plugin " + std::string(EDGESTAMP_PLUGIN_PATH) +
                              " (edgestamp_estimators " + version + "): naive";
  const std::string copy =
      "host: plugin " + copy_path().string() + " (edgestamp_estimators " + version + "): ts_copy";
  EXPECT_EQ(plugin_lines, (std::vector<std::string>{builtin, copy, builtin, copy})) << run.err;
  EXPECT_NE(run.err.find("host: 300 batches, 600 estimates, 0 invalid"), std::string::npos)
      << run.err;
}

}  // namespace
}  // namespace edgestamp
