// `edgestamp compare CONFIG [--out DIR]`: every scenario of the config in simulated time,
// every estimator through the plugin; a table on stdout, CSVs and plots in DIR.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/compare/compare_config.hpp"
#include "edgestamp/compare/compare_report.hpp"
#include "edgestamp/compare/compare_runner.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/executable_layout.hpp"
#include "edgestamp/core/plugin_loader.hpp"

namespace edgestamp {
namespace {

struct CompareOptions {
  std::string config;
  std::string out;
  std::string plugin;
  bool plots = true;
  std::vector<std::string> overrides;  // --set
};

std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Plots come from matplotlib under Debian's interpreter (the python3 on PATH may be another
// build without Debian's packages). A missing plotter is a warning: the numbers stand.
void make_plots(const std::string& dir) {
  const char* script_env = std::getenv("EDGESTAMP_PLOT_SCRIPT");
  const std::string script =
      script_env != nullptr && *script_env != '\0'
          ? script_env
          : (executable_layout().data_directory / "plot_compare.py").string();
  const char* python_env = std::getenv("EDGESTAMP_PYTHON");
  const std::string python =
      python_env != nullptr && *python_env != '\0' ? python_env : "/usr/bin/python3";
  if (!std::filesystem::exists(script)) {
    std::fprintf(stderr, "edgestamp: warning: plots skipped: %s not found\n", script.c_str());
    return;
  }
  const std::string command = shell_quoted(python) + " " + shell_quoted(script) + " " +
                              shell_quoted(dir) + " --out " + shell_quoted(dir + "/plots");
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::fprintf(stderr, "edgestamp: warning: plots failed (%s exited with %d)\n", script.c_str(),
                 status);
  }
}

void progress(std::size_t done, std::size_t total, const std::string& name) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / total);
  std::fprintf(stderr, "\r[%s%s] %zu/%zu %-40.40s",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done, total,
               name.c_str());
  if (done == total) std::fprintf(stderr, "\r%*s\r", kWidth + 60, "");
  std::fflush(stderr);
}

void run_compare(const CompareOptions& options) {
  const CompareConfig config =
      load_compare_config(ConfigNode::load_file(options.config, options.overrides));
  std::shared_ptr<PluginLibrary> plugin;
  try {
    plugin = PluginLibrary::open_shared(resolve_plugin_path(options.plugin, config.plugin));
  } catch (const Error& e) {
    // A path from the config is the config's mistake: say where it was written.
    const bool from_config = options.plugin.empty() && !config.plugin.empty();
    if (from_config) throw Error(config.plugin_location + e.what());
    throw;
  }
  const std::string out = !options.out.empty()
                              ? options.out
                              : "results/" + std::filesystem::path(options.config).stem().string();

  const bool show_progress = ::isatty(STDERR_FILENO) == 1 && config.scenarios.size() > 1;
  std::vector<ScenarioRun> runs;
  runs.reserve(config.scenarios.size());
  for (const ScenarioEntry& scenario : config.scenarios) {
    if (show_progress) progress(runs.size(), config.scenarios.size(), scenario.name);
    runs.push_back(run_scenario(scenario, config, *plugin));
  }
  if (show_progress) progress(runs.size(), runs.size(), "");

  print_report(stdout, config, runs);
  std::uint64_t lost = 0;
  for (const ScenarioRun& run : runs) lost += run.events_lost;
  if (lost > 0) {
    std::printf("\nnote: the card's FIFO dropped %llu events (flagged EVENTS_LOST)\n",
                static_cast<unsigned long long>(lost));
  }
  try {
    write_results(out, config, runs);
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    // The run is done and its configuration was fine: a results file that cannot be written
    // (a full disk, a directory that cannot be made) is a failure of the run, exit 1.
    throw RuntimeFailure(e.what());
  }
  std::fflush(stdout);
  if (options.plots) make_plots(out);
  std::printf("\nresults: %s/summary.csv, ranking.csv, overall_ranking.csv%s, <scenario>/*.csv%s\n",
              out.c_str(), config.tuned ? ", tuning.csv" : "",
              options.plots ? (", plots in " + out + "/plots").c_str() : "");
}

}  // namespace
}  // namespace edgestamp

void add_compare_command(CLI::App& app) {
  auto options = std::make_shared<edgestamp::CompareOptions>();
  CLI::App* compare =
      app.add_subcommand("compare", "Compare estimators on simulated or replayed encoder data");
  compare->add_option("config", options->config, "YAML configuration")->required();
  compare->add_option("--out", options->out, "Output directory (default: results/<config name>)");
  compare->add_option("--plugin", options->plugin, "Estimator plugin (overrides the config)");
  compare->add_flag("!--no-plots", options->plots, "Write CSVs and the table only");
  edgestamp::add_set_option(*compare, options->overrides);
  compare->callback([options] { edgestamp::run_compare(*options); });
}
