// What every `compare` report shares: number formatting, RFC 4180 fields, an output file that
// reports write errors by name, and aligned text tables.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace edgestamp {

std::string format(const char* pattern, double value);
// %.9g: enough digits that a CSV round-trips the ranking decisions made on these numbers.
std::string number(double value);
// %.17g: every double written so that reading it back gives the same double (a trace is
// data to analyse and to compare bit for bit, e.g. against the Python binding).
std::string exact(double value);
// RFC 4180: names from a sweep over several keys contain commas ("ts[events=8,skip=3]").
std::string field(const std::string& text);

// A file written line by line; opening and closing failures throw Error naming the path.
class File {
 public:
  explicit File(const std::filesystem::path& path);
  ~File();
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  void line(const std::string& text);
  void close();

 private:
  std::filesystem::path path_;
  std::FILE* handle_;
};

// Rows padded to a common width per column: the first `left_columns` left-aligned (names),
// the rest right-aligned (numbers); trailing blanks trimmed.
void print_aligned(std::FILE* out, const std::vector<std::vector<std::string>>& rows,
                   std::size_t left_columns);

}  // namespace edgestamp
