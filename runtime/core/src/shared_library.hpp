// Opening a user's shared library (an estimator plugin, a card driver): the file is checked
// before dlopen maps it, and every failure is one line naming the file.
#pragma once

#include <memory>
#include <string>

namespace edgestamp {

struct DlCloser {
  void operator()(void* handle) const;
};
using DlHandle = std::unique_ptr<void, DlCloser>;

// 'text', for names and paths in messages.
std::string quoted(const std::string& text);

// Newlines of a dlerror or of a library's own message folded: one error, one line.
std::string one_line(std::string text);

// The library at `path`, loaded RTLD_NOW | RTLD_LOCAL. `what` names it in messages ("plugin",
// "card driver"): "plugin 'x.so': no such file". Throws Error for a missing file, a
// directory, a file that is not a loadable shared object of this machine, or dlopen's
// refusal.
DlHandle open_shared_library(const std::string& what, const std::string& path);

}  // namespace edgestamp
