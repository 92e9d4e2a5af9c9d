// `echo` and `monitor` output as a table, CSV or JSON Lines (estimate_monitor.hpp).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"

namespace edgestamp {

namespace {

// %.17g reads back as the same double; JSON and CSV have no NaN or infinity.
std::string number(double value, OutputFormat format) {
  if (!std::isfinite(value)) return format == OutputFormat::kJson ? "null" : "";
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string whole(unsigned long long value) { return std::to_string(value); }

// A JSON string: quotes, backslashes and control bytes escaped (a name is the plugin's or the
// config's text, and a control byte would split a line of JSON Lines).
std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", byte);
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

struct Field {
  const char* name;
  std::string value;  // already formatted; `text` fields are quoted in JSON and CSV
  bool text = false;
};

std::string line_of(const std::vector<Field>& fields, OutputFormat format) {
  std::string out = format == OutputFormat::kJson ? "{" : "";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    if (format == OutputFormat::kJson) {
      out += (i == 0 ? "\"" : ",\"") + std::string(f.name) +
             "\":" + (f.text ? json_string(f.value) : f.value);
    } else {
      out += (i == 0 ? "" : ",") + (f.text ? csv_field(f.value) : f.value);
    }
  }
  return out + (format == OutputFormat::kJson ? "}\n" : "\n");
}

std::string header_of(const std::vector<Field>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i)
    out += (i == 0 ? "" : ",") + std::string(fields[i].name);
  return out + "\n";
}

std::vector<Field> row_fields(const MonitorRow& r, OutputFormat f, double t_s) {
  return {{"t_s", number(t_s, f)},
          {"axis", whole(r.axis)},
          {"estimator", r.estimator, true},
          {"total", whole(r.total)},
          {"rate_hz", number(r.rate_hz, f)},
          {"rms_velocity", number(r.rms_velocity, f)},
          {"rms_acceleration", number(r.rms_acceleration, f)},
          {"latency_p50_us", number(r.latency_p50_us, f)},
          {"latency_p99_us", number(r.latency_p99_us, f)},
          {"age_ms", number(r.age_newest_ms, f)},
          {"age_p50_ms", number(r.age_p50_ms, f)},
          {"age_max_ms", number(r.age_max_ms, f)},
          {"not_valid", whole(r.not_valid)},
          {"flagged", whole(r.flagged)},
          {"late", whole(r.late)},
          {"stale", whole(r.stale)}};
}

std::vector<Field> estimate_fields(const msg::Estimate& e, OutputFormat f) {
  return {{"axis", whole(e.axis())},
          {"estimator", std::string(e.estimator().data()), true},
          {"sequence", whole(static_cast<unsigned long long>(e.source_sequence_number()))},
          {"t_s", number(e.sample_time_s(), f)},
          {"position", number(e.position(), f)},
          {"velocity", number(e.velocity(), f)},
          {"acceleration", number(e.acceleration(), f)},
          {"status", whole(e.status())},
          {"flags", status::describe(e.status()), true}};
}

}  // namespace

std::vector<std::string> output_format_names() { return {"table", "csv", "json"}; }

OutputFormat parse_output_format(const std::string& name) {
  if (name == "table") return OutputFormat::kTable;
  if (name == "csv") return OutputFormat::kCsv;
  if (name == "json") return OutputFormat::kJson;
  throw Error("--format " + escaped(name, 64) + ": give table, csv or json");
}

std::string format_monitor(const std::vector<MonitorRow>& rows, OutputFormat format, double t_s,
                           bool header) {
  if (format == OutputFormat::kTable) return "\n" + format_monitor(rows);
  std::string out;
  if (header && format == OutputFormat::kCsv) out += header_of(row_fields(MonitorRow{}, format, 0));
  for (const MonitorRow& r : rows) out += line_of(row_fields(r, format, t_s), format);
  return out;
}

std::string format_estimate(const msg::Estimate& e, OutputFormat format, bool header) {
  if (format == OutputFormat::kTable) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "axis %u %-12s seq %8llu t %9.4f pos % .6e vel % .6e acc % .6e ", e.axis(),
                  e.estimator().data(), static_cast<unsigned long long>(e.source_sequence_number()),
                  e.sample_time_s(), e.position(), e.velocity(), e.acceleration());
    return line + status::describe(e.status()) + "\n";
  }
  const std::vector<Field> fields = estimate_fields(e, format);
  return (header && format == OutputFormat::kCsv ? header_of(fields) : "") +
         line_of(fields, format);
}

}  // namespace edgestamp
