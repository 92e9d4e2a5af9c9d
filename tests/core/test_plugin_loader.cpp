#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/executable_layout.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

::testing::AssertionResult OneLine(const std::string& text) {
  if (!text.empty() && text.find('\n') == std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "not one line: '" << text << "'";
}

// The message of the Error that `action` throws, so each test can say what it must contain.
std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected edgestamp::Error";
  return {};
}

std::string open_error(const std::string& path) {
  return error_of([&] { PluginLibrary::open(path); });
}

const Axis kAxis{1.0e6, 1.0};

using test::TempDir;

TEST(PluginLoader, MissingFileNamesThePath) {
  const std::string path = "/nonexistent/libedgestamp_missing.so";
  const std::string message = open_error(path);
  EXPECT_TRUE(Contains(message, path));
  EXPECT_TRUE(Contains(message, "no such file"));
  EXPECT_TRUE(OneLine(message));
}

TEST(PluginLoader, DirectoryIsRefused) {
  TempDir dir;
  const std::string message = open_error(dir.path().string());
  EXPECT_TRUE(Contains(message, dir.path().string()));
  EXPECT_TRUE(Contains(message, "directory"));
}

TEST(PluginLoader, LibraryWithoutEntryPointIsNotAPlugin) {
  const std::string message = open_error(EDGESTAMP_TEST_NOT_A_PLUGIN);
  EXPECT_TRUE(Contains(message, EDGESTAMP_TEST_NOT_A_PLUGIN));
  EXPECT_TRUE(Contains(message, "edgestamp_plugin_v2"));
  EXPECT_TRUE(OneLine(message));
}

TEST(PluginLoader, TextFileIsNotASharedLibrary) {
  TempDir dir;
  const std::filesystem::path fake = dir.path() / "x.so";
  std::ofstream(fake) << "this is a text file, not an ELF shared object\n";
  const std::string message = open_error(fake.string());
  EXPECT_TRUE(Contains(message, fake.string()));
  EXPECT_TRUE(Contains(message, "shared library"));
  EXPECT_TRUE(OneLine(message));
}

// `head -c N plugin.so > t.so`: the program headers promise segments past the end of the
// file, and dlopen's mmap of them is SIGBUS on first touch. Refused before dlopen instead.
TEST(PluginLoader, ATruncatedPluginIsRefusedBeforeDlopenNotCrashed) {
  TempDir dir;
  std::ifstream in(EDGESTAMP_PLUGIN_PATH, std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(whole.size(), 40000u);
  // Cut inside the loadable segments (the text is past 40 000 bytes in every build type): a
  // cut only through the debug sections at the end is still a loadable library.
  for (const std::size_t length :
       {std::size_t{20000}, std::size_t{40000}, std::size_t{100}, std::size_t{10}}) {
    SCOPED_TRACE(length);
    const std::filesystem::path cut = dir.path() / ("t" + std::to_string(length) + ".so");
    std::ofstream(cut, std::ios::binary).write(whole.data(), static_cast<std::streamsize>(length));
    const std::string message = open_error(cut.string());
    EXPECT_TRUE(Contains(message, cut.string()));
    EXPECT_TRUE(Contains(message, length < 64 ? "not an ELF file" : "truncated"));
    EXPECT_TRUE(OneLine(message));
  }
}

// dlopen of a FIFO blocks until a writer appears: a plugin path is checked to be a regular
// file first.
TEST(PluginLoader, AFifoIsRefusedWithoutWaitingForAWriter) {
  TempDir dir;
  const std::filesystem::path fifo = dir.path() / "plugin.so";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string message = open_error(fifo.string());
  EXPECT_TRUE(Contains(message, "not a regular file"));
  EXPECT_TRUE(OneLine(message));
}

TEST(PluginLoader, WrongAbiVersionNamesBothVersions) {
  const std::string message = open_error(EDGESTAMP_TEST_WRONG_ABI);
  EXPECT_TRUE(Contains(message, EDGESTAMP_TEST_WRONG_ABI));
  EXPECT_TRUE(Contains(message, "ABI 999"));
  EXPECT_TRUE(Contains(message, "ABI " + std::to_string(EDGESTAMP_ABI_VERSION)));
}

TEST(PluginLoader, AnAbi1PluginIsNamedAsOldNotAsNoPlugin) {
  const std::string message = open_error(EDGESTAMP_TEST_ABI1);
  EXPECT_TRUE(Contains(message, EDGESTAMP_TEST_ABI1));
  EXPECT_TRUE(Contains(message, "built for edgestamp ABI 1 (edgestamp_plugin_v1)"));
  EXPECT_TRUE(Contains(message, "ABI " + std::to_string(EDGESTAMP_ABI_VERSION)));
}

// ABI 2: the learned state crosses the boundary as text, both ways, and an estimator that
// learns nothing has nothing to save and refuses a table.
TEST(PluginLoader, LearnedStateCrossesTheBoundary) {
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis{20e6, 2.0 * 3.14159265358979323846 / 400.0};
  const auto calibrated = library->create("cal", "time_stamping", axis, {{"calibrate", "true"}});
  EXPECT_EQ(calibrated->learned_state(), "");
  std::string table = "edgestamp-edge-calibration 1\ncounts_per_rev 400\n";
  for (int e = 0; e < 400; ++e) table += std::to_string(e) + " 0.01 0.009 64\n";
  EXPECT_EQ(calibrated->restore_state(table), "");
  EXPECT_TRUE(Contains(calibrated->restore_state("junk\n"), "not an edge calibration file"));
  const auto naive = library->create("naive", "naive_difference", axis, {});
  EXPECT_EQ(naive->learned_state(), "");
  EXPECT_FALSE(naive->restore_state(table).empty());
}

TEST(PluginLoader, TheFlagWinsOverTheConfigWhichWinsOverTheDefault) {
  EXPECT_EQ(resolve_plugin_path("flag.so", "config.so"), "flag.so");
  EXPECT_EQ(resolve_plugin_path("", "config.so"), "config.so");
  EXPECT_EQ(resolve_plugin_path("", ""), default_plugin_path());
}

TEST(PluginLoader, LoadsTheRealPlugin) {
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  EXPECT_EQ(library->path(), EDGESTAMP_PLUGIN_PATH);
  EXPECT_EQ(library->descriptor().abi_version, EDGESTAMP_ABI_VERSION);
  const std::vector<std::string> names = library->strategy_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "naive_difference"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "time_stamping"), names.end());
  EXPECT_TRUE(library->has_strategy("time_stamping"));
  EXPECT_FALSE(library->has_strategy("time_stamp"));
}

TEST(PluginLoader, UnknownStrategyListsTheKnownOnes) {
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const std::string message = error_of([&] { library->create("axis0", "kalman", kAxis, {}); });
  EXPECT_TRUE(Contains(message, "axis0"));
  EXPECT_TRUE(Contains(message, "kalman"));
  EXPECT_TRUE(Contains(message, "naive_difference"));
  EXPECT_TRUE(Contains(message, "time_stamping"));
}

TEST(PluginLoader, InvalidParameterNamesEstimatorAndKey) {
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const std::string message = error_of([&] {
    library->create("spindle", "time_stamping", kAxis, {{"events", "1"}, {"order", "2"}});
  });
  EXPECT_TRUE(Contains(message, "spindle"));
  EXPECT_TRUE(Contains(message, "events"));
  EXPECT_TRUE(OneLine(message));
}

// A PLL's stability check needs the controller's rate: the host knows it from the card, so a
// config need not repeat it (docs/plugins.md, "Keys the host fills in"). 100 Hz at order 2 is
// stable at 20 kHz, not at the plugin's default 1 kHz.
TEST(PluginLoader, TheHostFillsInTheControllerRateForAStrategyThatTakesIt) {
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  EXPECT_TRUE(library->takes_parameter("pll", "rate_hz"));
  EXPECT_TRUE(library->takes_parameter("pll", "bandwidth_hz"));
  EXPECT_FALSE(library->takes_parameter("time_stamping", "rate_hz"));
  EXPECT_FALSE(library->takes_parameter("pll", "rate"));

  const std::vector<Parameter> fast{{"bandwidth_hz", "100"}};
  EXPECT_FALSE(error_of([&] { library->create("loop", "pll", kAxis, fast); }).empty());
  EXPECT_NE(library->create_for_host("loop", "pll", kAxis, fast, 20000.0), nullptr);
  const std::vector<Parameter> filled = library->host_parameters("pll", fast, 20000.0);
  ASSERT_EQ(filled.size(), 1u);
  EXPECT_EQ(filled[0].key, "rate_hz");
  EXPECT_EQ(filled[0].value, "20000");

  // The config's own value wins, and a strategy without the key gets nothing.
  const std::vector<Parameter> own{{"bandwidth_hz", "100"}, {"rate_hz", "1000"}};
  EXPECT_TRUE(library->host_parameters("pll", own, 20000.0).empty());
  EXPECT_FALSE(
      error_of([&] { library->create_for_host("loop", "pll", kAxis, own, 20000.0); }).empty());
  EXPECT_TRUE(library->host_parameters("time_stamping", {}, 20000.0).empty());
}

// Constant velocity: one count every 100 ticks, ten events per 1000-tick controller sample.
Estimate run_constant_velocity(Estimator& estimator, int samples) {
  constexpr std::int64_t kTicksPerEvent = 100;
  constexpr std::int64_t kTicksPerSample = 1000;
  std::vector<Event> events;
  std::int64_t count = 0;
  Estimate estimate{};
  for (int s = 1; s <= samples; ++s) {
    const std::int64_t sample_ticks = s * kTicksPerSample;
    events.clear();
    for (std::int64_t t = sample_ticks - kTicksPerSample + kTicksPerEvent / 2; t < sample_ticks;
         t += kTicksPerEvent) {
      events.push_back({t, ++count});
    }
    const Sample sample{
        sample_ticks, count, events.data(), static_cast<std::uint32_t>(events.size()), 0, 0, 0};
    estimate = estimator.update(sample);
  }
  return estimate;
}

TEST(PluginLoader, EstimatorKeepsTheLibraryLoaded) {
  auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  std::unique_ptr<Estimator> estimator = library->create("axis0", "time_stamping", kAxis, {});
  std::weak_ptr<PluginLibrary> observer = library;
  library.reset();
  EXPECT_FALSE(observer.expired());  // the estimator's reference is what keeps the code mapped

  const Estimate estimate = run_constant_velocity(*estimator, 50);
  EXPECT_NE(estimate.status & EDGESTAMP_STATUS_VALID, 0u);
  estimator->reset();
  run_constant_velocity(*estimator, 5);

  estimator.reset();
  EXPECT_TRUE(observer.expired());
}

TEST(DefaultPluginPath, EnvironmentOverrides) {
  ASSERT_EQ(::setenv("EDGESTAMP_PLUGIN", "/opt/custom/plugin.so", 1), 0);
  EXPECT_EQ(default_plugin_path(), "/opt/custom/plugin.so");
  ::unsetenv("EDGESTAMP_PLUGIN");
}

// This test program runs from the build tree (build/tests): the build's own plugin, build/lib.
// The installed layouts (lib/edgestamp, lib/<multiarch>/edgestamp) are the install test's.
TEST(DefaultPluginPath, FromTheBuildTreeIsTheBuildsPlugin) {
  ::unsetenv("EDGESTAMP_PLUGIN");
  const ExecutableLayout layout = executable_layout();
  EXPECT_TRUE(layout.build_tree);
  const std::filesystem::path path = default_plugin_path();
  EXPECT_EQ(path, layout.plugin_directory / "libedgestamp_estimators.so");
  EXPECT_EQ(path.filename(), "libedgestamp_estimators.so");
  EXPECT_EQ(path.parent_path().filename(), "lib");
  EXPECT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_FALSE(Contains(path.string(), ".."));
  EXPECT_TRUE(std::filesystem::exists(layout.data_directory / "plot_compare.py"));
}

}  // namespace
}  // namespace edgestamp
