// The benchmarks' reports as JSON, through nlohmann::json: ordered_json keeps the keys in
// the order a reader expects, doubles are written with every digit they need to read back
// unchanged, and NaN or infinity (a path that received nothing, a meter not run) become null.
#include <nlohmann/json.hpp>

#include <string>

#include "edgestamp/benchmarks/latency_bench.hpp"
#include "edgestamp/benchmarks/scale_bench.hpp"

namespace edgestamp {
namespace {

using Json = nlohmann::ordered_json;

std::string text(const Json& json) { return json.dump(2) + "\n"; }

Json distribution(const Distribution& d) {
  return {{"p50", d.p50_us}, {"p99", d.p99_us}, {"max", d.max_us}, {"mean", d.mean_us}};
}

Json latency_rows(const std::vector<LatencyStats>& rows) {
  Json results = Json::array();
  for (const LatencyStats& s : rows) {
    results.push_back({{"path", s.path},
                       {"transport", s.transport},
                       {"samples", s.samples},
                       {"lost", s.lost},
                       {"min_us", s.min_us},
                       {"mean_us", s.mean_us},
                       {"stdev_us", s.stdev_us},
                       {"p50_us", s.p50_us},
                       {"p90_us", s.p90_us},
                       {"p99_us", s.p99_us},
                       {"p9999_us", s.p9999_us},
                       {"max_us", s.max_us},
                       {"host_p50_us", s.host_p50_us}});
  }
  return results;
}

Json latency_ratio_list(const std::vector<LatencyStats>& rows) {
  Json ratios = Json::array();
  for (const LatencyRatio& ratio : latency_ratios(rows)) {
    ratios.push_back({{"path", ratio.path},
                      {"baseline", ratio.baseline},
                      {"transport", ratio.transport},
                      {"p50", ratio.p50},
                      {"p99", ratio.p99},
                      {"p99_block_median", ratio.p99_block_median}});
  }
  return ratios;
}

Json spread(const RatioSpread& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"repeats", s.repeats}};
}

}  // namespace

std::string latency_json(const LatencyReport& r) {
  Json json = {
      {"benchmark", "edgestamp latency"},
      {"measure",
       "batch publish to receipt of the batch's last estimate, one steady clock, microseconds"},
      {"mode", r.rate_hz > 0.0 ? "paced" : "ping-pong"},
      {"rate_hz", r.rate_hz},
      {"warmup", r.warmup},
      {"samples", r.samples},
      {"block", r.block},
      {"timeout_s", r.timeout_s},
      {"estimates_per_batch", r.estimates_per_batch},
      {"domain_id", r.domain_id},
      {"fifo_priority", r.fifo_priority},
      {"order", r.order},
      {"repeat", r.repeat},
      {"seconds", r.seconds},
      {"results", latency_rows(r.rows)},
      {"ratios", latency_ratio_list(r.rows)},
      {"ratio_spread", Json::array()},
      {"repeats", Json::array()}};
  for (const LatencyRatioSpread& s : latency_ratio_spreads(r)) {
    json["ratio_spread"].push_back({{"path", s.path},
                                    {"baseline", s.baseline},
                                    {"transport", s.transport},
                                    {"p50", spread(s.p50)},
                                    {"p99", spread(s.p99)},
                                    {"p99_block_median", spread(s.p99_block_median)}});
  }
  for (const std::vector<LatencyStats>& rows : r.repeats) {
    json["repeats"].push_back(
        {{"results", latency_rows(rows)}, {"ratios", latency_ratio_list(rows)}});
  }
  return text(json);
}

std::string scale_json(const ScaleReport& report) {
  Json json = {{"benchmark", "edgestamp scale"}, {"estimators", report.estimators},
               {"transport", report.transport},  {"samples", report.samples},
               {"profile", report.profile},      {"cpu", report.cpu},
               {"card_cpu", report.card_cpu},    {"fifo_priority", report.fifo_priority},
               {"consumer", report.consumer},    {"seconds", report.seconds},
               {"warmup_s", report.warmup_s},    {"allowed_misses", report.allowed_misses},
               {"domain_id", report.domain_id},  {"wall_s", report.wall_s},
               {"runs", Json::array()},          {"searches", Json::array()}};
  for (const ScaleRun& r : report.runs) {
    json["runs"].push_back({{"rate_hz", r.rate_hz},
                            {"axes", r.axes},
                            {"seconds", r.seconds},
                            {"batches", r.batches},
                            {"estimates", r.estimates},
                            {"written", r.written},
                            {"received", r.received},
                            {"lost", r.lost},
                            {"duplicates", r.duplicates},
                            {"failures", r.failures},
                            {"card_periods", r.card_periods},
                            {"card_missed", r.card_missed},
                            {"host_misses", r.host_misses},
                            {"consumer_misses", r.consumer_misses},
                            {"cpu_pct", r.cpu_pct},
                            {"card_pct", r.card_pct},
                            {"host_pct", r.host_pct},
                            {"consumer_pct", r.consumer_pct},
                            {"take_pct", r.take_pct},
                            {"process_pct", r.process_pct},
                            {"write_pct", r.write_pct},
                            {"host_us_per_axis_period", r.host_us_per_axis_period()},
                            {"process_us", distribution(r.process)},
                            {"host_us", distribution(r.host)},
                            {"deliver_us", distribution(r.deliver)},
                            {"done_us", distribution(r.done)},
                            {"consumer_us", distribution(r.consumer)},
                            {"completed", r.completed},
                            {"passed", r.passed()}});
  }
  for (const ScaleSearch& s : report.searches) {
    json["searches"].push_back({{"rate_hz", s.rate_hz},
                                {"largest_passed", s.largest_passed},
                                {"smallest_failed", s.smallest_failed}});
  }
  return text(json);
}

}  // namespace edgestamp
