#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "edgestamp/core/error.hpp"

namespace {

// The last line of defence of "one error, one line": a control byte that reached a message
// unescaped (a name from a plugin, a path with a newline) is shown as \xNN here.
void print_error(const char* what) {
  std::string line;
  for (const char* c = what; *c != '\0'; ++c) {
    const auto byte = static_cast<unsigned char>(*c);
    line += byte < 0x20 || byte == 0x7f ? edgestamp::escaped(std::string(1, *c), 1)
                                        : std::string(1, *c);
  }
  std::cerr << "edgestamp: error: " << line << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Encoder velocity and acceleration by time stamping", "edgestamp"};
  app.require_subcommand(1);
  add_compare_command(app);
  add_plugins_command(app);
  add_node_commands(app);
  add_demo_command(app);
  add_latency_command(app);
  add_scale_command(app);
  add_record_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ValidationError& e) {
    // A value the option refuses (its number_check, cli_options.hpp) is the user's mistake in
    // what the command is to do, like one in its configuration: one line, exit 2. CLI11's own
    // report would take two lines and its exit code.
    print_error(e.what());
    return 2;
  } catch (const CLI::ConversionError& e) {
    print_error(e.what());
    return 2;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const edgestamp::ReportedFailure&) {
    return 2;
  } catch (const edgestamp::ReportedRuntimeFailure&) {
    return 1;
  } catch (const edgestamp::Error& e) {
    print_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not a configuration error but still a failure of this run (e.g. out of memory).
    print_error(e.what());
    return 2;
  }
  return 0;
}
