// Opening the files a user names (configurations, event logs, calibration tables, plugins)
// so that no path can hang or exhaust the process: opened non-blocking (a FIFO without a
// writer would block open() for ever), typed on the open descriptor (nothing can be swapped
// in between), and read only once the type and size are known.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <string>
#include <utility>

namespace edgestamp {

// A file descriptor closed on every path out.
class FileDescriptor {
 public:
  FileDescriptor() = default;
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor();
  FileDescriptor(FileDescriptor&& other) noexcept : fd_(other.release()) {}
  FileDescriptor& operator=(FileDescriptor&& other) noexcept;
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;

  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_ = -1;
};

// An open file: `error` is 0, or the errno of the failed open() or fstat() (fd then -1).
struct OpenedFile {
  FileDescriptor fd;
  struct stat info {};
  int error = 0;

  bool regular() const { return error == 0 && S_ISREG(info.st_mode); }
  std::uint64_t size() const { return static_cast<std::uint64_t>(info.st_size); }
};

// Opens `path` read-only, close-on-exec and non-blocking, and fstats the descriptor.
OpenedFile open_for_reading(const std::string& path);

// "a directory", "a FIFO", "a socket", "a character device", "a block device", or
// "not a regular file", for a message about a file that must be regular.
const char* file_kind(mode_t mode);

// The message of an errno, as strerror gives it ("No such file or directory").
std::string error_text(int error);

// Reads from `fd` until end of file into `out`, at most `max_bytes` (more is an error:
// returns EFBIG). Returns 0 or the errno of the failed read.
int read_to_end(int fd, std::string& out, std::uint64_t max_bytes);

}  // namespace edgestamp
