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
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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
