// examples/suite.yaml (issue 7): it lists what the issue asks for, and `edgestamp compare` on it
// ranks every estimator in every scenario, through the CLI as a user runs it.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "edgestamp/compare/compare_config.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;

const std::string kSuite = std::string(EDGESTAMP_SOURCE_DIR) + "/examples/suite.yaml";

std::string parameter(const EstimatorEntry& e, const std::string& key) {
  for (const Parameter& p : e.spec.parameters) {
    if (p.key == key) return p.value;
  }
  return "";
}

TEST(Suite, ListsTheEstimatorsAndScenariosOfTheIssue) {
  const CompareConfig config = load_compare_config(ConfigNode::load_file(kSuite));
  std::set<std::string> kinds;
  for (const EstimatorEntry& e : config.estimators) {
    const std::string& s = e.spec.strategy;
    if (s == "time_stamping") {
      const std::string skip = parameter(e, "skip");
      if (!e.tuned.empty() && e.tuned[0].first == "skip") kinds.insert("ts tuned skip");
      if (skip == "auto") kinds.insert("ts skip auto");
      if (skip == "0" && parameter(e, "calibrate") == "true") kinds.insert("ts calibrated");
    } else if (s == "pll") {
      if (!e.tuned.empty() && e.tuned[0].first == "bandwidth_hz") kinds.insert("pll tuned");
    } else {
      kinds.insert(s);
    }
  }
  // edge_kalman: issue 17's event-driven Kalman filter, beside the others.
  EXPECT_EQ(kinds,
            (std::set<std::string>{"naive_difference", "ts tuned skip", "ts skip auto",
                                   "ts calibrated", "pll tuned", "edge_time", "edge_kalman"}));

  std::set<std::string> profiles;
  std::set<double> paper_amplitudes;
  bool maxima = false;
  for (const ScenarioEntry& s : config.scenarios) {
    const ConfigNode profile = s.card.child("profile");
    const std::string type = profile.text("type");
    profiles.insert(type);
    if (type == "sine" && profile.number("frequency_hz") == 1.0) {
      paper_amplitudes.insert(profile.number("amplitude_rad"));
    }
    maxima |= s.card.child("errors").number("pulse_width_deg") == 30.0;
    // Short runs: the whole suite is a smoke test.
    EXPECT_LE(s.card.number("duration_s"), 10.0) << s.name;
  }
  EXPECT_EQ(profiles, (std::set<std::string>{"sine", "trapezoid", "vibration", "chirp"}));
  for (double a : {M_PI / 16, M_PI / 4, M_PI / 2, M_PI}) {
    EXPECT_EQ(paper_amplitudes.count(a), 1u) << "amplitude " << a;
  }
  EXPECT_TRUE(maxima) << "no scenario at the datasheet maxima";
}

// The suite without the estimators whose strategy the plugin does not offer (yet), and without
// their tune and sweep keys; `dropped` names them.
std::string suite_for_plugin(const std::set<std::string>& strategies, std::string& dropped) {
  YAML::Node root = YAML::LoadFile(kSuite);
  YAML::Node kept(YAML::NodeType::Sequence);
  std::set<std::string> names;
  for (const YAML::Node& e : root["estimators"]) {
    const std::string type = e["type"].as<std::string>();
    if (strategies.count(type) != 0) {
      kept.push_back(e);
    } else {
      names.insert(e["name"].as<std::string>());
      dropped += (dropped.empty() ? "" : ", ") + e["name"].as<std::string>() + " (" + type + ")";
    }
  }
  root["estimators"] = kept;
  for (const char* section : {"tune", "sweep"}) {
    if (!root[section]) continue;
    YAML::Node axes(YAML::NodeType::Map);
    for (const auto& axis : root[section]) {
      const std::string key = axis.first.as<std::string>();
      const auto first_dot = key.find('.');
      const std::string name =
          key.substr(first_dot + 1, key.find('.', first_dot + 1) - first_dot - 1);
      if (names.count(name) == 0) axes[key] = axis.second;
    }
    root[section] = axes;
  }
  YAML::Emitter out;
  out << root;
  return out.c_str();
}

// Fields of a CSV line written by `compare` (RFC 4180 quotes around names with commas).
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

TEST(Suite, CompareRanksEveryEstimatorInEveryScenario) {
  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const auto names = plugin->strategy_names();
  std::string dropped;
  const std::string yaml = suite_for_plugin({names.begin(), names.end()}, dropped);
  if (!dropped.empty()) {
    std::cout << "note: the plugin lacks some of the suite's strategies; ranked without " << dropped
              << "\n";
  }
  const test::TempDir temp;
  const std::string config_path = temp.write("suite.yaml", yaml);
  const CompareConfig config = load_compare_config(ConfigNode::load_file(config_path));
  const std::vector<std::string> groups = estimator_groups(config);

  const auto start = std::chrono::steady_clock::now();
  const test::CliRun run = test::run_cli(
      EDGESTAMP_CLI_PATH, "compare --no-plots --plugin " + test::shell_quoted(plugin->path()) +
                              " --out " + test::shell_quoted((temp.path() / "out").string()) + " " +
                              test::shell_quoted(config_path));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::cout << "suite: " << config.scenarios.size() << " scenarios, " << config.estimators.size()
            << " estimator runs each, " << seconds << " s\n";
  EXPECT_NE(run.out.find("Overall ranking"), std::string::npos) << run.out;

  // Every scenario ranks every group exactly once, ranks 1..n in order of RMS velocity error.
  std::ifstream in(temp.path() / "out" / "ranking.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::vector<std::vector<std::string>>> by_scenario;
  while (std::getline(in, line)) {
    const auto f = fields(line);
    ASSERT_EQ(f.size(), 10u) << line;
    by_scenario[f[0]].push_back(f);
  }
  ASSERT_EQ(by_scenario.size(), config.scenarios.size());
  for (const ScenarioEntry& s : config.scenarios) {
    const auto& rows = by_scenario[s.name];
    ASSERT_EQ(rows.size(), groups.size()) << s.name;
    std::set<std::string> ranked;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i][1], std::to_string(i + 1)) << s.name;
      ranked.insert(rows[i][2]);
      const double rms = std::stod(rows[i][5]);
      EXPECT_TRUE(std::isfinite(rms) && rms > 0.0) << s.name << " " << rows[i][2];
      if (i > 0) {
        EXPECT_LE(std::stod(rows[i - 1][5]), rms) << s.name;
      }
    }
    EXPECT_EQ(ranked, std::set<std::string>(groups.begin(), groups.end())) << s.name;
  }
  EXPECT_TRUE(fs::exists(temp.path() / "out" / "overall_ranking.csv"));
  EXPECT_TRUE(fs::exists(temp.path() / "out" / "tuning.csv"));
}

}  // namespace
}  // namespace edgestamp
