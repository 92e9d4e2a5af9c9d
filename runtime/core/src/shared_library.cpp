#include "shared_library.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cerrno>
#include <system_error>

#include "edgestamp/core/error.hpp"
#include "elf_check.hpp"

namespace edgestamp {

void DlCloser::operator()(void* handle) const { ::dlclose(handle); }

std::string quoted(const std::string& text) { return "'" + text + "'"; }

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

namespace {

// stat first: dlopen's message for a missing file is a generic "cannot open shared object
// file", and for a directory it is misleading.
void check_file(const std::string& what, const std::string& path) {
  const auto fail = [&](const std::string& problem) {
    throw Error(what + " " + quoted(path) + ": " + problem);
  };
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) fail("no such file");
    fail("cannot access: " + std::generic_category().message(error));
  }
  if (S_ISDIR(info.st_mode)) fail("is a directory, not a shared library");
  if (const std::string problem = elf_shared_object_problem(path); !problem.empty()) {
    fail("not a loadable shared library: " + problem);
  }
}

std::string last_dl_error(const std::string& path) {
  const char* raw = ::dlerror();
  std::string text = raw != nullptr ? raw : "unknown dlopen error";
  // dlerror usually repeats the path as "PATH: ..."; it is already at the front of the message.
  const std::string prefix = path + ": ";
  if (text.starts_with(prefix)) text.erase(0, prefix.size());
  return one_line(text);
}

}  // namespace

DlHandle open_shared_library(const std::string& what, const std::string& path) {
  check_file(what, path);
  // Without a slash dlopen searches LD_LIBRARY_PATH and the system directories instead of
  // opening the file that stat just found.
  const std::string dl_path = path.find('/') == std::string::npos ? "./" + path : path;
  DlHandle handle{::dlopen(dl_path.c_str(), RTLD_NOW | RTLD_LOCAL)};
  if (!handle) {
    throw Error(what + " " + quoted(path) +
                ": not a loadable shared library: " + last_dl_error(dl_path));
  }
  return handle;
}

}  // namespace edgestamp
