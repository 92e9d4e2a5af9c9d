#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>

#include "commands.hpp"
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

}  // namespace

void add_plugins_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("plugins", "List the strategies a plugin offers");
  // Owned by the callback: the option writes into it during parse, the callback reads it after.
  auto path = std::make_shared<std::string>();
  sub->add_option("path", *path,
                  "Plugin file (default: $EDGESTAMP_PLUGIN, else "
                  "../lib/libedgestamp_estimators.so next to edgestamp)");
  sub->callback([path] {
    print_plugin(std::cout, *edgestamp::PluginLibrary::open(edgestamp::resolve_plugin_path(*path)));
  });
}
