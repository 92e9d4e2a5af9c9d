#include "edgestamp/core/csv_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <utility>

namespace edgestamp {

namespace {

// File text goes into a one-line message: control and non-ASCII bytes (a stray \r, NULs
// from a log cut off by a power loss, a UTF-8 byte order mark before the header) are shown
// escaped, and a long binary line is clipped.
std::string shown(const std::string& text) { return escaped(text, 40); }

std::string in_quotes(const std::string& text) { return "'" + shown(text) + "'"; }

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i > 0 ? "," : "") + names[i];
  return out;
}

bool is_blank(const std::string& line) {
  return line.find_first_not_of(" \t") == std::string::npos;
}

std::string field_name(std::size_t index) { return "field " + std::to_string(index + 1); }

}  // namespace

CsvReader::CsvReader(std::string path, std::vector<std::string> header)
    : path_(std::move(path)), header_(std::move(header)) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of blocking, and
  // fstat then refuses it. The type is checked on the open descriptor, not the name, so
  // nothing can be swapped in between.
  OpenedFile file = open_for_reading(path_);
  if (file.error != 0) throw error(0, "cannot open: " + error_text(file.error));
  // A directory would read as empty and be reported as "file is empty".
  if (S_ISDIR(file.info.st_mode)) throw error(0, "cannot open: " + error_text(EISDIR));
  if (!file.regular()) {
    throw error(0, std::string("is ") + file_kind(file.info.st_mode) +
                       ", not a regular file: give a CSV file");
  }
  fd_ = std::move(file.fd);
  buffer_.resize(64 * 1024);
  bool too_long = false;
  if (!read_line(too_long)) throw error(0, "file is empty");
  // Compared on the first bytes alone: a file of garbage without newlines (or a sparse
  // file of NULs) is refused after one buffer, not after reading it into memory.
  if (too_long || line_ != joined(header_)) {
    throw error(line_number_,
                "header is " + in_quotes(line_) + ", expected " + in_quotes(joined(header_)));
  }
}

bool CsvReader::fill() {
  for (;;) {
    const ssize_t n = ::read(fd_.get(), buffer_.data(), buffer_.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw error(line_number_ + 1, std::string("read error: ") + std::strerror(errno));
    buffer_begin_ = 0;
    buffer_end_ = static_cast<std::size_t>(n);
    return n > 0;
  }
}

bool CsvReader::read_line(bool& too_long) {
  line_.clear();
  too_long = false;
  bool any = false;
  for (;;) {
    if (buffer_begin_ == buffer_end_ && !fill()) {
      if (!any) return false;
      line_terminated_ = false;
      break;
    }
    any = true;
    const char* begin = buffer_.data() + buffer_begin_;
    const char* end = buffer_.data() + buffer_end_;
    const char* newline = std::find(begin, end, '\n');
    const auto length = static_cast<std::size_t>(newline - begin);
    // One byte more than the limit is kept, so that a line of exactly the limit plus its
    // \r still fits; the check below is on the line without the \r.
    if (line_.size() + length > kMaxCsvLineBytes + 1) {
      line_.append(begin, kMaxCsvLineBytes + 1 - line_.size());
      too_long = true;
      break;
    }
    line_.append(begin, length);
    buffer_begin_ += length;
    if (newline != end) {
      ++buffer_begin_;
      line_terminated_ = true;
      break;
    }
  }
  ++line_number_;
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  if (line_.size() > kMaxCsvLineBytes) {
    too_long = true;
    line_.resize(kMaxCsvLineBytes);
  }
  return true;
}

bool CsvReader::read_line() {
  bool too_long = false;
  if (!read_line(too_long)) return false;
  if (too_long) {
    throw error(line_number_, "line is longer than " + std::to_string(kMaxCsvLineBytes) +
                                  " bytes: not a line of this file (" + in_quotes(line_) + ")");
  }
  return true;
}

bool CsvReader::next(CsvRow& row) {
  if (!read_line()) return false;
  // A blank line is refused rather than skipped: in a recorded log it usually marks where
  // a truncated file was appended to or two logs were concatenated.
  if (is_blank(line_)) throw error(line_number_, "blank line");

  row.line = line_number_;
  std::size_t count = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line_.find(',', start);
    const std::size_t end = comma == std::string::npos ? line_.size() : comma;
    if (count < header_.size()) {
      if (row.fields.size() <= count) row.fields.emplace_back();
      row.fields[count].assign(line_, start, end - start);
    }
    ++count;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  row.fields.resize(std::min(count, header_.size()));

  // Without a newline the writer may have been stopped mid-row. A short row, or one whose
  // last field is empty, is certainly cut; a row with every field present may still have
  // lost digits of its last field, which no text format can detect.
  const bool short_row = count < header_.size();
  if (!line_terminated_ && (short_row || (count == header_.size() && row.fields.back().empty()))) {
    throw error(line_number_, short_row ? "last line is truncated (no newline and fewer fields)"
                                        : "last line is truncated (no newline, last field empty)");
  }
  if (count != header_.size()) {
    throw error(line_number_, std::to_string(count) + (count == 1 ? " field" : " fields") +
                                  ", expected " + std::to_string(header_.size()));
  }
  return true;
}

std::uint64_t CsvReader::parse_uint64(const CsvRow& row, std::size_t index, unsigned bits) const {
  const std::string& text = row.fields.at(index);
  // from_chars alone would accept a value followed by junk; check the whole field first.
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
    throw error(row.line, field_name(index) + " " + in_quotes(text) +
                              " is not an unsigned integer" + column(index));
  }
  std::uint64_t value = 0;
  const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), value);
  const bool fits = code == std::errc{} && (bits >= 64 || (value >> bits) == 0);
  if (!fits) {
    const std::string name = index < header_.size() ? header_[index] : field_name(index);
    throw error(row.line, "field '" + name + "' = " + shown(text) + " does not fit in " +
                              std::to_string(bits) + " bits");
  }
  return value;
}

double CsvReader::parse_double(const CsvRow& row, std::size_t index) const {
  const std::string& text = row.fields.at(index);
  double value = 0.0;
  const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (code == std::errc::result_out_of_range) {
    throw error(row.line,
                field_name(index) + " " + in_quotes(text) + " is out of range" + column(index));
  }
  if (code != std::errc{} || end != text.data() + text.size()) {
    throw error(row.line,
                field_name(index) + " " + in_quotes(text) + " is not a number" + column(index));
  }
  if (!std::isfinite(value)) {
    throw error(row.line, field_name(index) + " " + in_quotes(text) + " is not a finite number" +
                              column(index));
  }
  return value;
}

std::string CsvReader::column(std::size_t index) const {
  // "field 2" alone makes the user count commas; the header's name says which value it is.
  return index < header_.size() ? " (column '" + header_[index] + "')" : std::string{};
}

Error CsvReader::error(std::size_t line, const std::string& what) const {
  return Error(path_ + (line > 0 ? ":" + std::to_string(line) : std::string{}) + ": " + what);
}

}  // namespace edgestamp
