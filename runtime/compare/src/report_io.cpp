#include "report_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

std::string number(double value) { return format("%.9g", value); }

std::string exact(double value) { return format("%.17g", value); }

std::string field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

File::File(const std::filesystem::path& path) : path_(path) {
  handle_ = std::fopen(path.c_str(), "w");
  if (handle_ == nullptr) {
    throw Error(path.string() + ": cannot write: " + std::strerror(errno));
  }
}

File::~File() {
  if (handle_ != nullptr) std::fclose(handle_);
}

void File::line(const std::string& text) { std::fprintf(handle_, "%s\n", text.c_str()); }

void File::close() {
  const bool failed = std::ferror(handle_) != 0;
  const int closed = std::fclose(handle_);
  handle_ = nullptr;
  if (failed || closed != 0) throw Error(path_.string() + ": write failed");
}

void print_aligned(std::FILE* out, const std::vector<std::vector<std::string>>& rows,
                   std::size_t left_columns) {
  std::vector<std::size_t> width;
  for (const auto& row : rows) {
    if (width.size() < row.size()) width.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c < left_columns ? row[c] + pad : pad + row[c];
      if (c + 1 < row.size()) line += "  ";
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::fprintf(out, "%s\n", line.c_str());
  }
}

}  // namespace edgestamp
