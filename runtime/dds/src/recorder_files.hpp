// The files of a recording: CSV files that only ever end on a whole sample, and the YAML
// files, replaced atomically. Internal to the dds layer.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/recorder.hpp"

namespace edgestamp {

// Rows are buffered and written with write(2) up to the end of the last whole sample: a
// recorder killed between two flushes leaves each file ending on a complete row of a complete
// sample. A failed write (a full disk) cuts the file back to what it held before. The file is
// opened for each flush only, so that a recording of a thousand axes (and their segments)
// holds no descriptors between flushes.
struct RecordingWriter::OpenFile {
  OpenFile(const std::string& dir, const std::string& relative)
      : path((std::filesystem::path(dir) / relative).string()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(path + ": cannot create: " + std::strerror(errno));
    ::close(fd);
  }

  void append(const char* text, std::size_t n) { buffer.append(text, n); }
  void append(const std::string& text) { buffer += text; }
  void end_sample() { complete = buffer.size(); }

  void flush() {
    if (complete == 0) return;
    const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot open to append: " + std::strerror(errno));
    std::size_t done = 0;
    int error = 0;
    while (done < complete && error == 0) {
      const ssize_t n = ::write(fd, buffer.data() + done, complete - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error = n < 0 ? errno : EIO;
      } else {
        done += static_cast<std::size_t>(n);
      }
    }
    if (error != 0) {
      // Back to the last whole sample on disk: never half a row in a log. Should the cut
      // fail too, the error below is reported all the same.
      [[maybe_unused]] const int cut = ::ftruncate(fd, static_cast<off_t>(on_disk));
    }
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) throw Error(path + ": write failed: " + std::strerror(error));
    on_disk += done;
    buffer.erase(0, complete);
    complete = 0;
  }

  std::string path;
  std::string buffer;
  std::size_t complete = 0;  // bytes of `buffer` up to the end of the last whole sample
  std::size_t on_disk = 0;
};

// Writes `text` to `path` by way of a temporary and rename(2): a reader (or a recorder killed
// meanwhile) sees the old file or the new one, never half of one. Throws Error naming it.
inline void write_atomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(temporary + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  int error = 0;
  while (done < text.size() && error == 0) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : EIO;
    } else {
      done += static_cast<std::size_t>(n);
    }
  }
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && std::rename(temporary.c_str(), path.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    throw Error(path + ": write failed: " + std::strerror(error));
  }
}

}  // namespace edgestamp
