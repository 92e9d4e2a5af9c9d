// A strict reader for the small numeric CSV files users hand the runtime (recorded event
// logs, truth tables). No quoting, no trimming, no blank lines, no comments: one skipped or
// misread row would silently shift every sample after it, so anything that is not exactly
// the expected shape is refused with a one-line Error "FILE:LINE: what".
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

struct CsvRow {
  std::size_t line = 0;             // 1-based line in the file; the header is line 1
  std::vector<std::string> fields;  // exactly as many as the header has columns
};

class CsvReader {
 public:
  // Opens `path` and checks that its first line is exactly `header` joined by commas.
  // Throws Error if the file cannot be opened, is empty or has another header.
  CsvReader(std::string path, std::vector<std::string> header);

  // Reads the next row into `row`, reusing its storage; false at the end of the file.
  // Accepts \n and \r\n line endings, and a last line without a newline if it is complete.
  // Throws Error on a blank line, a wrong number of fields or a truncated last line.
  bool next(CsvRow& row);

  const std::string& path() const noexcept { return path_; }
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
  bool read_line();
  std::string column(std::size_t index) const;  // " (column 'NAME')" for messages

  std::string path_;
  std::vector<std::string> header_;
  std::ifstream in_;
  std::string line_;
  std::size_t line_number_ = 0;
  bool line_terminated_ = true;  // the line just read ended in a newline
};

}  // namespace edgestamp
