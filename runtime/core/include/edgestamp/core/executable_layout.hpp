// Where the edgestamp executable finds the files shipped with it: the estimator plugin (and
// the bundled card drivers beside it) and the plot scripts, relative to the executable itself.
#pragma once

#include <filesystem>

namespace edgestamp {

struct ExecutableLayout {
  std::filesystem::path plugin_directory;  // libedgestamp_estimators.so, libedgestamp_card_*.so
  std::filesystem::path data_directory;    // plot_compare.py, plot_suite.py
  bool build_tree = false;                 // running from the build tree, not an install
};

// From /proc/self/exe. In the build tree (build/bin, build/tests) the plugin is in build/lib and
// the scripts in build/share/edgestamp; installed, in the GNUInstallDirs places chosen at configure
// time (cmake/EdgestampLayout.cmake), e.g. ../lib/x86_64-linux-gnu/edgestamp from /usr/bin. Throws
// Error when the executable cannot be located.
ExecutableLayout executable_layout();

}  // namespace edgestamp
