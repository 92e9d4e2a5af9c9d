#include <fastrtps/config.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "commands.hpp"
#include "edgestamp/card_abi.h"
#include "edgestamp/core/error.hpp"
#include "edgestamp/plugin_abi.h"

#ifndef EDGESTAMP_VERSION
#error "EDGESTAMP_VERSION (the project's version) comes from runtime/CMakeLists.txt"
#endif

namespace {

// What `--version` and `version` print: the versions a bug report or a plugin author needs
// (a plugin or card driver of another ABI is refused, so both ABIs are shown).
std::string version_text() {
  return std::string("edgestamp ") + EDGESTAMP_VERSION + "\nplugin ABI " +
         std::to_string(EDGESTAMP_ABI_VERSION) + "\ncard driver ABI " +
         std::to_string(EDGESTAMP_CARD_ABI_VERSION) + "\nFast DDS " FASTRTPS_VERSION_STR;
}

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
  app.set_version_flag("--version", version_text(), "Print the versions and exit");
  app.add_subcommand("version", "Print the versions (as --version)")->callback([] {
    std::printf("%s\n", version_text().c_str());
  });

  // Exit codes (README, docs/cli.md): 0 success (--help and --version included), 2 every
  // usage or configuration error, 1 a failure while the command ran.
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
    // --help and --version are successes CLI11 prints itself. Every other parse error (an
    // unknown option, a missing argument) is a usage error: one line naming it, exit 2, where
    // CLI11 would return its own codes (105, 106, 109, ...) that no script can rely on.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    print_error((std::string(e.what()) + " (see --help)").c_str());
    return 2;
  } catch (const edgestamp::ReportedFailure&) {
    return 2;
  } catch (const edgestamp::ReportedRuntimeFailure&) {
    return 1;
  } catch (const edgestamp::RuntimeFailure& e) {
    print_error(e.what());
    return 1;
  } catch (const edgestamp::Error& e) {
    print_error(e.what());
    return 2;
  } catch (const std::bad_alloc& e) {
    print_error(e.what());
    return 1;
  } catch (const std::exception& e) {
    // Not an Error of ours: a library's exception while reading the input. Still one line.
    print_error(e.what());
    return 2;
  }
  return 0;
}
