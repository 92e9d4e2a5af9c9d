// Learned tables in `compare`: a scenario is its own encoder, so a table is bound to the
// scenario's name and to its card's identity; another scenario or another disc is refused in
// one line naming the file, and the file is kept.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/estimator.hpp"
#include "expect_throw.hpp"
#include "file_text.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

std::string config(const fs::path& table, const std::string& scenario, const std::string& seed) {
  return R"(
reference: exact
card:
  lines: 100
  duration_s: 10
  errors: {cycle_deg: 5.5, pulse_width_deg: 30, phase_deg: 15, seed: )" +
         seed + R"(}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
estimators:
  - {name: ts0_cal, type: time_stamping, skip: 0, calibrate: true, calibration_file: ")" +
         table.string() + R"("}
scenarios:
  - {name: )" +
         scenario + "}\n";
}

ScenarioRun run(const std::string& yaml) {
  static auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const CompareConfig c = load_compare_config(ConfigNode::from_string(yaml, "cal.yaml"));
  return run_scenario(c.scenarios[0], c, *plugin);
}

// The first estimate flagged CALIBRATED: early when a table was restored, late when learned.
std::size_t first_calibrated(const ScenarioRun& r) {
  const std::vector<Estimate>& e = r.estimators[0].estimates;
  for (std::size_t k = 0; k < e.size(); ++k) {
    if ((e[k].status & status::kCalibrated) != 0) return k;
  }
  return e.size();
}

TEST(CompareLearnedTables, AScenarioLoadsOnlyTheTableOfItsNameAndCard) {
  const test::TempDir dir;
  const fs::path table = dir.path() / "cal.txt";
  const std::size_t learning = first_calibrated(run(config(table, "slow", "3")));
  const std::string learned = test::file_text(table);
  ASSERT_NE(learned.find("# axis slow\n"), std::string::npos) << learned.substr(0, 200);

  test::expect_throw<Error>(
      [&] { run(config(table, "fast", "3")); },
      {table.string() + ": line 2: written for axis slow, this is axis fast"});
  EXPECT_EQ(test::file_text(table), learned);
  test::expect_throw<Error>(
      [&] { run(config(table, "slow", "4")); },
      {table.string() + ": line 6: encoder fingerprint ", "(card.errors.seed 3 -> 4)"});
  EXPECT_EQ(test::file_text(table), learned);

  // Its own scenario and card restore it: calibrated from the first revolutions on.
  const std::size_t restored = first_calibrated(run(config(table, "slow", "3")));
  EXPECT_LT(restored, learning) << "the table was not restored";
  EXPECT_NE(test::file_text(table), learned) << "learned more: saved again";
}

}  // namespace
}  // namespace edgestamp
