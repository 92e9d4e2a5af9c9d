#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "edgestamp/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Encoder velocity and acceleration by time stamping", "edgestamp"};
  app.require_subcommand(1);
  add_compare_command(app);
  add_plugins_command(app);
  add_node_commands(app);
  add_demo_command(app);
  add_latency_command(app);
  add_scale_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ValidationError& e) {
    // A value the option refuses (its number_check, cli_options.hpp) is the user's mistake in
    // what the command is to do, like one in its configuration: one line, exit 2. CLI11's own
    // report would take two lines and its exit code.
    std::cerr << "edgestamp: error: " << e.what() << '\n';
    return 2;
  } catch (const CLI::ConversionError& e) {
    std::cerr << "edgestamp: error: " << e.what() << '\n';
    return 2;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const edgestamp::ReportedFailure&) {
    return 2;
  } catch (const edgestamp::Error& e) {
    std::cerr << "edgestamp: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    // Not a configuration error but still a failure of this run (e.g. out of memory).
    std::cerr << "edgestamp: error: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
