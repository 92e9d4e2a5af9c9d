#include "edgestamp/core/executable_layout.hpp"

#include <system_error>

#include "edgestamp/core/error.hpp"

// Set on this file only (runtime/CMakeLists.txt), so another install prefix recompiles one file.
#ifndef EDGESTAMP_BUILD_DIR
#error "EDGESTAMP_BUILD_DIR (the build tree) must be defined"
#endif
#ifndef EDGESTAMP_BIN_TO_PLUGIN_DIR
#error "EDGESTAMP_BIN_TO_PLUGIN_DIR (bin -> plugin folder, installed) must be defined"
#endif
#ifndef EDGESTAMP_BIN_TO_DATA_DIR
#error "EDGESTAMP_BIN_TO_DATA_DIR (bin -> share/edgestamp, installed) must be defined"
#endif

namespace edgestamp {

namespace {

std::filesystem::path normal(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::path canonical = std::filesystem::weakly_canonical(path, error);
  return error ? path.lexically_normal() : canonical;
}

}  // namespace

ExecutableLayout executable_layout() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    throw Error("cannot locate the edgestamp executable (/proc/self/exe: " + error.message() +
                "); set EDGESTAMP_PLUGIN to the plugin file");
  }
  const std::filesystem::path bin = normal(exe.parent_path());
  const std::filesystem::path build = normal(EDGESTAMP_BUILD_DIR);
  ExecutableLayout layout;
  // The build tree is recognised by the folders it writes executables to (build/bin, and
  // build/tests for the test programs), not by which files happen to exist: an installed
  // executable never falls back to a stray plugin in ../lib.
  layout.build_tree = bin == build / "bin" || bin == build / "tests";
  if (layout.build_tree) {
    layout.plugin_directory = build / "lib";
    layout.data_directory = build / "share/edgestamp";
  } else {
    layout.plugin_directory = normal(bin / EDGESTAMP_BIN_TO_PLUGIN_DIR);
    layout.data_directory = normal(bin / EDGESTAMP_BIN_TO_DATA_DIR);
  }
  return layout;
}

}  // namespace edgestamp
