#include "compare_report.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include "edgestamp/runtime/error.hpp"

namespace edgestamp {

namespace {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

std::string number(double value) { return format("%.9g", value); }

// RFC 4180: names from a sweep over several keys contain commas ("ts[events=8,skip=3]").
std::string field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

const EstimatorRun* find(const ScenarioRun& run, const std::string& name) {
  for (const EstimatorRun& e : run.estimators) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

// Reduction of the RMS error relative to the baseline: +54 % means 54 % smaller.
std::string improvement(double rms, double baseline_rms) {
  if (!(baseline_rms > 0.0)) return "-";
  const double ratio = rms / baseline_rms;
  if (ratio > 10.0) return format("%.0fx worse", ratio);  // a percentage would read -25000 %
  return format("%+.1f%%", 100.0 * (1.0 - ratio));
}

struct File {
  explicit File(const std::filesystem::path& path) : path_(path) {
    handle_ = std::fopen(path.c_str(), "w");
    if (handle_ == nullptr) {
      throw Error(path.string() + ": cannot write: " + std::strerror(errno));
    }
  }
  ~File() {
    if (handle_ != nullptr) std::fclose(handle_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  void line(const std::string& text) { std::fprintf(handle_, "%s\n", text.c_str()); }
  void close() {
    const bool failed = std::ferror(handle_) != 0;
    const int closed = std::fclose(handle_);
    handle_ = nullptr;
    if (failed || closed != 0) throw Error(path_.string() + ": write failed");
  }

 private:
  std::filesystem::path path_;
  std::FILE* handle_;
};

void write_trace(const std::filesystem::path& path, const std::vector<double>& t_s,
                 const std::vector<Estimate>& estimates) {
  File file(path);
  file.line("sample,t,position,velocity,acceleration,status");
  for (std::size_t k = 0; k < estimates.size(); ++k) {
    const Estimate& e = estimates[k];
    file.line(std::to_string(k) + "," + number(t_s[k]) + "," + number(e.position) + "," +
              number(e.velocity) + "," + number(e.acceleration) + "," + std::to_string(e.status));
  }
  file.close();
}

}  // namespace

void print_table(std::FILE* out, const CompareConfig& config,
                 const std::vector<ScenarioRun>& runs) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"scenario", "estimator", "rms pos", "rms vel", "rms acc", "max pos", "max vel",
                  "max acc", "vel vs " + config.baseline, "acc vs " + config.baseline});
  rows.push_back({"", "", "[rad]", "[rad/s]", "[rad/s2]", "[rad]", "[rad/s]", "[rad/s2]", "", ""});
  for (const ScenarioRun& run : runs) {
    const EstimatorRun* baseline = find(run, config.baseline);
    for (const EstimatorRun& e : run.estimators) {
      if (!run.has_reference) {
        rows.push_back({run.name, e.name, "-", "-", "-", "-", "-", "-", "-", "-"});
        continue;
      }
      const auto& m = e.metrics;
      rows.push_back({run.name, e.name, format("%.3e", m.rms[0]), format("%.3e", m.rms[1]),
                      format("%.3e", m.rms[2]), format("%.3e", m.max[0]), format("%.3e", m.max[1]),
                      format("%.3e", m.max[2]), improvement(m.rms[1], baseline->metrics.rms[1]),
                      improvement(m.rms[2], baseline->metrics.rms[2])});
    }
  }
  std::vector<std::size_t> width(rows.front().size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c < 2 ? row[c] + pad : pad + row[c];  // names left, numbers right
      if (c + 1 < row.size()) line += "  ";
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::fprintf(out, "%s\n", line.c_str());
  }
}

void write_results(const std::string& dir, const CompareConfig& config,
                   const std::vector<ScenarioRun>& runs) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw Error(dir + ": cannot create the output directory: " + error.message());

  File summary(fs::path(dir) / "summary.csv");
  summary.line(
      "scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
      "max_velocity,max_acceleration");
  for (const ScenarioRun& run : runs) {
    for (const EstimatorRun& e : run.estimators) {
      const auto& m = e.metrics;
      std::string line =
          field(run.name) + "," + field(e.name) + "," + std::to_string(e.estimates.size());
      for (double v : {m.rms[0], m.rms[1], m.rms[2], m.max[0], m.max[1], m.max[2]}) {
        line += "," + (run.has_reference ? number(v) : std::string());
      }
      summary.line(line);
    }
  }
  summary.close();

  File parameters(fs::path(dir) / "parameters.csv");
  parameters.line("scenario,estimator,key,value");
  for (std::size_t s = 0; s < runs.size(); ++s) {
    for (const auto& [key, value] : config.scenarios[s].parameters) {
      parameters.line(field(runs[s].name) + ",," + field(key) + "," + field(value));
    }
    for (const EstimatorEntry& e : config.estimators) {
      for (const auto& [key, value] : e.parameters) {
        parameters.line(field(runs[s].name) + "," + field(e.spec.name) + "," + field(key) + "," +
                        field(value));
      }
    }
  }
  parameters.close();

  for (const ScenarioRun& run : runs) {
    const fs::path scenario_dir = fs::path(dir) / run.name;
    fs::create_directories(scenario_dir, error);
    if (error) throw Error(scenario_dir.string() + ": cannot create: " + error.message());
    for (const EstimatorRun& e : run.estimators) {
      write_trace(scenario_dir / (e.name + ".csv"), run.t_s, e.estimates);
    }
    if (run.has_reference) {
      std::vector<Estimate> reference;
      reference.reserve(run.reference.size());
      for (const TruthSample& t : run.reference) {
        reference.push_back({t.position_rad, t.velocity_rad_s, t.acceleration_rad_s2, 0, 0, 0, 0});
      }
      write_trace(scenario_dir / "reference.csv", run.t_s, reference);
    }
  }
}

}  // namespace edgestamp
