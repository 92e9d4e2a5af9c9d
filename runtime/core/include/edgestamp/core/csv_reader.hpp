// A strict reader for the small numeric CSV files users hand the runtime (recorded event
// logs, truth tables). No quoting, no trimming, no blank lines, no comments: one skipped or
// misread row would silently shift every sample after it, so anything that is not exactly
// the expected shape is refused with a one-line Error "FILE:LINE: what".
//
// Memory stays bounded whatever the file holds: only regular files are read (a FIFO would
// block, /dev/zero never ends), the header is checked from the first bytes before any row
// is read, and a line longer than kMaxCsvLineBytes is refused instead of being buffered.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/file_access.hpp"

namespace edgestamp {

// Longest line read, without its line ending. The files this reads have a few short numeric
// fields (a row of four %.17g doubles is under 100 bytes); more is binary garbage or a file
// without newlines, which must not be read into one string.
inline constexpr std::size_t kMaxCsvLineBytes = 4096;

struct CsvRow {
  std::size_t line = 0;             // 1-based line in the file; the header is line 1
  std::vector<std::string> fields;  // exactly as many as the header has columns
};

class CsvReader {
 public:
  // Opens `path` and checks that its first line is exactly `header` joined by commas.
  // Throws Error if the file cannot be opened, is not a regular file (checked before any
  // read, so a FIFO cannot block), is empty or has another header.
  CsvReader(std::string path, std::vector<std::string> header);
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  // Reads the next row into `row`, reusing its storage; false at the end of the file.
  // Accepts \n and \r\n line endings, and a last line without a newline if it is complete.
  // Throws Error on a blank line, a wrong number of fields, a truncated last line or a line
  // longer than kMaxCsvLineBytes.
  bool next(CsvRow& row);

  const std::string& path() const noexcept { return path_; }
  // Rows read so far by next() (the header not counted).
  std::uint64_t rows() const noexcept { return line_number_ > 0 ? line_number_ - 1 : 0; }
  const std::vector<std::string>& header() const noexcept { return header_; }

  // Field `index` (0-based) of `row` as an unsigned decimal integer of at most `bits` bits:
  // digits only, no sign, no spaces. Throws Error naming the line and the field.
  std::uint64_t parse_uint64(const CsvRow& row, std::size_t index, unsigned bits = 64) const;

  // Field `index` (0-based) of `row` as a finite double, in std::from_chars syntax (so no
  // leading '+' or spaces). NaN and infinities are refused.
  double parse_double(const CsvRow& row, std::size_t index) const;

  // An Error reading "PATH:LINE: what", or "PATH: what" for line 0 (the file as a whole).
  Error error(std::size_t line, const std::string& what) const;

 private:
  // Reads the next line into line_, at most kMaxCsvLineBytes; false at the end of the file.
  // `too_long` is set instead of throwing when the line was longer (then line_ holds its
  // first kMaxCsvLineBytes bytes), so that the header check can show what the file starts with.
  bool read_line(bool& too_long);
  bool read_line();  // throws for a line that is too long
  bool fill();       // more bytes into buffer_; false at the end of the file
  std::string column(std::size_t index) const;  // " (column 'NAME')" for messages

  std::string path_;
  std::vector<std::string> header_;
  FileDescriptor fd_;
  std::vector<char> buffer_;
  std::size_t buffer_begin_ = 0, buffer_end_ = 0;
  std::string line_;
  std::size_t line_number_ = 0;
  bool line_terminated_ = true;  // the line just read ended in a newline
};

}  // namespace edgestamp
