// The subcommands of the edgestamp CLI. Each registers itself with a callback, so main only
// parses; a callback reports failure by throwing edgestamp::Error.
#pragma once

#include <exception>

namespace CLI {
class App;
}  // namespace CLI

namespace edgestamp {
// A failure a command has already reported on stderr (one error line): main exits 2 without
// a second line.
class ReportedFailure : public std::exception {
 public:
  const char* what() const noexcept override { return "reported"; }
};

// A failure while a command ran (not its configuration), already reported on stderr (one
// error line): main exits 1.
class ReportedRuntimeFailure : public std::exception {
 public:
  const char* what() const noexcept override { return "reported (run time)"; }
};
}  // namespace edgestamp

// `edgestamp record CONFIG --out DIR`: a live card's batches as replay logs and a compare
// configuration.
void add_record_command(CLI::App& app);

// `edgestamp plugins [PATH]`: what a plugin file offers.
void add_plugins_command(CLI::App& app);

// `edgestamp compare CONFIG [--out DIR]`: estimators side by side on simulated or replayed data.
void add_compare_command(CLI::App& app);

// `edgestamp card|host|run|echo|monitor`: the DDS nodes.
void add_node_commands(CLI::App& app);

// `edgestamp latency [CONFIG]`: end-to-end DDS latency, pipeline against a raw relay.
void add_latency_command(CLI::App& app);

// `edgestamp scale [CONFIG]`: the largest K axes one host process carries per rate.
void add_scale_command(CLI::App& app);

// `edgestamp demo ...`: runs estimators on a simulated encoder.
void add_demo_command(CLI::App& app);
