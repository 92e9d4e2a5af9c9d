#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "edgestamp/card_abi.h"
#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/plugin_loader.hpp"

namespace {

// The plugin writes one line per parameter; indenting each one keeps the listing readable
// when a plugin offers several strategies.
void print_indented(std::ostream& out, std::string_view text, std::string_view indent) {
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    if (!line.empty()) out << indent << line << '\n';
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
}

void print_plugin(std::ostream& out, const edgestamp::PluginLibrary& library) {
  const edgestamp_plugin_descriptor& d = library.descriptor();
  out << library.path() << '\n'
      << "  plugin  " << d.plugin_name << ' ' << d.plugin_version << '\n'
      << "  ABI     " << d.abi_version << '\n';
  for (std::uint32_t i = 0; i < d.strategy_count; ++i) {
    const edgestamp_strategy_info& s = d.strategies[i];
    out << '\n' << s.name << ": " << s.summary << '\n';
    if (*s.parameters == '\0') {
      out << "    (no parameters)\n";
    } else {
      print_indented(out, s.parameters, "    ");
    }
  }
  // Keys of every estimator entry that the host reads, not the plugin.
  out << "\nevery estimator (the host's keys, not the plugin's):\n"
      << "    name              required  [A-Za-z0-9._+=-]  the estimator's own name\n"
      << "    type              required  a strategy above\n"
      << "    calibration_file  none      path              a learning estimator's table, "
         "one per axis: {axis}, {estimator} (docs/runtime.md)\n"
      << "    plugin            --plugin  path              this estimator's own plugin, "
         "relative to the config's folder (docs/plugins.md)\n";
}

void print_card_driver(std::ostream& out, const edgestamp::CardDriverLibrary& library) {
  const edgestamp_card_descriptor& d = library.descriptor();
  out << library.path() << '\n'
      << "  card driver  " << d.driver_name << ' ' << d.driver_version << '\n'
      << "  card ABI     " << d.abi_version << '\n'
      << "\nparameters (card.parameters):\n";
  if (*d.parameters == '\0') {
    out << "    (no parameters)\n";
  } else {
    print_indented(out, d.parameters, "    ");
  }
  out << "\nthe host's keys of a driver card (docs/plugins.md):\n"
      << "    type             required  driver\n"
      << "    driver           required  path of this file\n"
      << "    axis             0         which axis of the card (axes: N takes 0..N-1)\n"
      << "    paced_by         host      host | driver (the driver's read sets the pace)\n"
      << "    stall_timeout_s  0.1       paced_by driver: the longest wait for a sample\n"
      << "    duration_s       none      end after this long; default: when the card ends\n";
}

// A file that is a card driver, not an estimator plugin, is listed as one.
bool is_card_driver(const std::string& path) {
  try {
    edgestamp::PluginLibrary::open(path);
    return false;
  } catch (const edgestamp::Error&) {
    try {
      edgestamp::CardDriverLibrary::open(path);
      return true;
    } catch (const edgestamp::Error&) {
      return false;  // neither: the plugin's message is the one shown
    }
  }
}

}  // namespace

void add_plugins_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "plugins", "List the strategies a plugin offers, or the parameters of a card driver");
  // Owned by the callback: the option writes into it during parse, the callback reads it after.
  auto path = std::make_shared<std::string>();
  sub->add_option("path", *path,
                  "Plugin or card driver file (default: $EDGESTAMP_PLUGIN, else the plugin "
                  "installed with edgestamp: build/lib, or lib/<multiarch>/edgestamp)");
  sub->callback([path] {
    const std::string file = edgestamp::resolve_plugin_path(*path);
    if (is_card_driver(file)) {
      print_card_driver(std::cout, *edgestamp::CardDriverLibrary::open(file));
      return;
    }
    print_plugin(std::cout, *edgestamp::PluginLibrary::open(file));
  });
}
