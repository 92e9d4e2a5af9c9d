// Issue 16, part 3: `echo --format` and `monitor --format` (table, csv, json): what a program
// reading them gets, exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/estimator.hpp"
#include "run_cli.hpp"

namespace edgestamp {
namespace {

msg::Estimate estimate(const char* name) {
  msg::Estimate e;
  e.axis(3);
  std::strncpy(e.estimator().data(), name, e.estimator().size() - 1);
  e.source_sequence_number(42);
  e.sample_time_s(0.042);
  e.position(0.1);
  e.velocity(-2.5);
  e.acceleration(std::numeric_limits<double>::quiet_NaN());
  e.status(status::kValid);
  return e;
}

TEST(OutputFormats, AnEstimateAsCsvHasAHeaderOnceAndExactNumbers) {
  const msg::Estimate e = estimate("ts,3");
  EXPECT_EQ(format_estimate(e, OutputFormat::kCsv, true),
            "axis,estimator,sequence,t_s,position,velocity,acceleration,status,flags\n"
            "3,\"ts,3\",42,0.042000000000000003,0.10000000000000001,-2.5,," +
                std::to_string(status::kValid) + ",VALID\n");
  const std::string later = format_estimate(e, OutputFormat::kCsv, false);
  EXPECT_EQ(later.find("axis,"), std::string::npos) << later;
  // %.17g reads back as the same double.
  EXPECT_EQ(std::stod(later.substr(later.find(",42,") + 4)), 0.042);
}

TEST(OutputFormats, AnEstimateAsJsonIsOneObjectALineWithNullForNotFinite) {
  const msg::Estimate e = estimate("a\"b\\c\n");
  EXPECT_EQ(format_estimate(e, OutputFormat::kJson, true),
            "{\"axis\":3,\"estimator\":\"a\\\"b\\\\c\\u000a\",\"sequence\":42,"
            "\"t_s\":0.042000000000000003,\"position\":0.10000000000000001,\"velocity\":-2.5,"
            "\"acceleration\":null,\"status\":" +
                std::to_string(status::kValid) + ",\"flags\":\"VALID\"}\n");
}

TEST(OutputFormats, AnEstimateAsATableIsTheLineEchoAlwaysPrinted) {
  const std::string line = format_estimate(estimate("ts"), OutputFormat::kTable, true);
  EXPECT_EQ(line.rfind("axis 3 ts           seq       42 t    0.0420 pos  1.000000e-01 vel "
                       "-2.500000e+00 acc ",
                       0),
            0u)
      << line;
  EXPECT_EQ(line.substr(line.size() - 7), " VALID\n") << line;
}

TEST(OutputFormats, MonitorRowsAsCsvAndJson) {
  MonitorRow row;
  row.axis = 1;
  row.estimator = "ts";
  row.total = 1000;
  row.rate_hz = 1000;
  row.rms_velocity = 0.25;
  row.late = 2;
  const std::vector<MonitorRow> rows = {row, row};
  const std::string csv = format_monitor(rows, OutputFormat::kCsv, 2.0, true);
  EXPECT_EQ(csv.substr(0, csv.find('\n') + 1),
            "t_s,axis,estimator,total,rate_hz,rms_velocity,rms_acceleration,latency_p50_us,"
            "latency_p99_us,age_ms,age_p50_ms,age_max_ms,not_valid,flagged,late,stale\n");
  EXPECT_NE(csv.find("\n2,1,ts,1000,1000,0.25,0,0,0,0,0,0,0,0,2,0\n"), std::string::npos) << csv;
  EXPECT_EQ(format_monitor(rows, OutputFormat::kCsv, 3.0, false).find("t_s"), std::string::npos);
  const std::string json = format_monitor(rows, OutputFormat::kJson, 2.0, true);
  EXPECT_EQ(json.substr(0, json.find('\n') + 1),
            "{\"t_s\":2,\"axis\":1,\"estimator\":\"ts\",\"total\":1000,\"rate_hz\":1000,"
            "\"rms_velocity\":0.25,\"rms_acceleration\":0,\"latency_p50_us\":0,"
            "\"latency_p99_us\":0,\"age_ms\":0,\"age_p50_ms\":0,\"age_max_ms\":0,"
            "\"not_valid\":0,\"flagged\":0,\"late\":2,\"stale\":0}\n");
  EXPECT_EQ(format_monitor(rows, OutputFormat::kTable, 2.0, true), "\n" + format_monitor(rows));
}

TEST(OutputFormats, AnUnknownFormatIsRefused) {
  EXPECT_EQ(parse_output_format("json"), OutputFormat::kJson);
  EXPECT_THROW(parse_output_format("xml"), Error);
  for (const char* command : {"echo", "monitor"}) {
    SCOPED_TRACE(command);
    const test::CliRun run =
        test::run_cli(EDGESTAMP_CLI_PATH, std::string(command) + " --format xml --seconds 0.1");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("--format"), std::string::npos) << run.err;
  }
}

}  // namespace
}  // namespace edgestamp
