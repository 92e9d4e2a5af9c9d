#include "edgestamp/core/learned_state.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

std::string why(int error) { return std::generic_category().message(error); }

// A file descriptor closed on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Returns 0 or the errno of the first failure.
int write_all(int fd, const std::string& text) {
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return ::fsync(fd) == 0 ? 0 : errno;
}

}  // namespace

std::optional<std::string> read_state_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    if (error) throw Error(path + ": cannot be read: " + error.message());
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in || !text) throw Error(path + ": cannot be read: " + why(errno));
  return text.str();
}

void write_state_file(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  const auto fail = [&](const std::string& what, int error) {
    ::unlink(temporary.c_str());
    throw Error(path + ": cannot be saved: " + what + (error != 0 ? ": " + why(error) : ""));
  };
  Fd fd(::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) {
    const int error = errno;
    throw Error(path + ": cannot be saved: " + temporary + ": " + why(error));
  }
  if (const int error = write_all(fd.get(), text); error != 0) fail("write", error);
  if (::close(fd.release()) != 0) fail("close", errno);
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("rename", errno);
  // The rename itself is durable only once the directory is.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  Fd dir(::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() >= 0) ::fsync(dir.get());
}

void load_learned_state(AxisChain& chain, const std::vector<std::string>& files) {
  for (std::size_t i = 0; i < chain.size() && i < files.size(); ++i) {
    if (files[i].empty()) continue;
    const std::optional<std::string> state = read_state_file(files[i]);
    if (!state) continue;  // nothing learned yet: the file is written when the axis ends
    const std::string refused = chain.estimator(i).restore_state(*state);
    if (!refused.empty()) throw Error(files[i] + ": " + refused);
  }
}

std::size_t save_learned_state(const AxisChain& chain, const std::vector<std::string>& files) {
  std::size_t written = 0;
  std::string first_failure;
  for (std::size_t i = 0; i < chain.size() && i < files.size(); ++i) {
    if (files[i].empty()) continue;
    const std::string state = chain.estimator(i).learned_state();
    if (state.empty()) continue;
    try {
      write_state_file(files[i], state);
      ++written;
    } catch (const Error& e) {
      if (first_failure.empty()) first_failure = e.what();
    }
  }
  if (!first_failure.empty()) throw Error(first_failure);
  return written;
}

}  // namespace edgestamp
