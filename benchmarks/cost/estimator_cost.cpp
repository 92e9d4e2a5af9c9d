// Cost of one update() on a realistic event stream (a simulated sine with reversals), for
// the strategies called directly and through the plugin's C entry point.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "strategy_registry.hpp"

namespace {

using edgestamp::Axis;
using edgestamp::Estimator;

const std::vector<edgestamp::sim::Batch>& stream() {
  // 100 lines x4, A = pi/2 rad, 1 Hz, 1 kHz, 50 ns: the paper's setting, ~0.4 events/sample.
  static const auto batches = [] {
    const double counts_per_rad = 400.0 / (2.0 * 3.141592653589793);
    const edgestamp::sim::SineProfile profile(1.5707963, 1.0, 0.3 / counts_per_rad);
    return edgestamp::sim::simulate_batches(profile, counts_per_rad, {20e6, 1e3}, 4000);
  }();
  return batches;
}

// Allocations of one pass over the stream, counted outside the timed loop (the benchmark
// library itself allocates now and then while it times). Must be 0: update() is real-time.
double allocations_per_update(Estimator& estimator,
                              const std::vector<edgestamp::sim::Batch>& batches) {
  const std::uint64_t before = edgestamp::allocations();
  for (const auto& batch : batches) benchmark::DoNotOptimize(estimator.update(batch.view()));
  estimator.reset();
  return static_cast<double>(edgestamp::allocations() - before) /
         static_cast<double>(batches.size());
}

// The worst case of a 64-entry FIFO: a full one every sample (60 000 -> 63 000 counts/s at
// 1 kHz, 60 to 63 events per update), for the work that grows with the events of a sample.
const std::vector<edgestamp::sim::Batch>& full_fifo_stream() {
  static const auto batches = [] {
    const edgestamp::sim::PolynomialProfile profile({0.3, 60000.0, 3000.0});
    return edgestamp::sim::simulate_batches(profile, 1.0, {20e6, 1e3}, 500);
  }();
  return batches;
}

void run_updates(benchmark::State& state, Estimator& estimator,
                 const std::vector<edgestamp::sim::Batch>& batches = stream()) {
  state.counters["allocs_per_update"] = allocations_per_update(estimator, batches);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator.update(batches[k].view()));
    if (++k == batches.size()) {
      k = 0;
      estimator.reset();
    }
  }
  state.SetItemsProcessed(state.iterations());
}

std::vector<edgestamp_param> time_stamping_params(const benchmark::State& state,
                                                  std::vector<std::string>& storage) {
  storage = {std::to_string(state.range(0)), std::to_string(state.range(1)),
             std::to_string(state.range(2))};
  return {
      {"events", storage[0].c_str()}, {"order", storage[1].c_str()}, {"skip", storage[2].c_str()}};
}

void BM_NaiveDirect(benchmark::State& state) {
  auto estimator = edgestamp::create_strategy("naive_difference", Axis{20e6, 1.0}, nullptr, 0);
  run_updates(state, *estimator);
}

void BM_TimeStampingDirect(benchmark::State& state) {
  std::vector<std::string> storage;
  const auto params = time_stamping_params(state, storage);
  auto estimator =
      edgestamp::create_strategy("time_stamping", Axis{20e6, 1.0}, params.data(), params.size());
  run_updates(state, *estimator);
}

void BM_TimeStampingPlugin(benchmark::State& state) {
  const auto library = edgestamp::PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  auto estimator = library->create("bench", "time_stamping", Axis{20e6, 1.0},
                                   {{"events", std::to_string(state.range(0))},
                                    {"order", std::to_string(state.range(1))},
                                    {"skip", std::to_string(state.range(2))}});
  run_updates(state, *estimator);
}

void BM_NaivePlugin(benchmark::State& state) {
  const auto library = edgestamp::PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  auto estimator = library->create("bench", "naive_difference", Axis{20e6, 1.0}, {});
  run_updates(state, *estimator);
}

// The strategies beyond the paper, at their defaults (issue 7), on the same stream.
struct Variant {
  const char* label;
  const char* strategy;
  std::vector<edgestamp_param> params;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> all{
      {"pll", "pll", {}},
      {"pll_order3", "pll", {{"order", "3"}}},
      {"edge_time", "edge_time", {}},
      {"ts_skip_auto", "time_stamping", {{"skip", "auto"}}},
      {"ts_calibrate", "time_stamping", {{"calibrate", "true"}, {"counts_per_rev", "400"}}},
      {"edge_kalman", "edge_kalman", {{"counts_per_rev", "400"}}},
  };
  return all;
}

// Variant state.range(0) of `all`, created directly, on `batches`.
void run_variant(benchmark::State& state, const std::vector<Variant>& all,
                 const std::vector<edgestamp::sim::Batch>& batches) {
  const Variant& v = all[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(v.label);
  auto estimator =
      edgestamp::create_strategy(v.strategy, Axis{20e6, 1.0}, v.params.data(), v.params.size());
  run_updates(state, *estimator, batches);
}

void BM_StrategyDirect(benchmark::State& state) { run_variant(state, variants(), stream()); }

// Time stamping's modes on a full FIFO every sample: auto-skip refits its derivative once
// per update, calibration learns at most 4 times per update (calibration_learns_per_update),
// once for an edge already calibrated (EdgeCalibration::kTrackingLearnsPerUpdate).
const std::vector<Variant>& full_fifo_variants() {
  static const std::vector<Variant> all{
      {"ts_skip3", "time_stamping", {{"skip", "3"}}},
      {"ts_skip_auto", "time_stamping", {{"skip", "auto"}}},
      {"ts_calibrate", "time_stamping", {{"calibrate", "true"}, {"counts_per_rev", "400"}}},
      {"ts_auto_calibrate",
       "time_stamping",
       {{"skip", "auto"}, {"calibrate", "true"}, {"counts_per_rev", "400"}}},
      {"ts_n64_m3", "time_stamping", {{"events", "64"}, {"order", "3"}}},
      {"ts_calibrate_learn1",
       "time_stamping",
       {{"calibrate", "true"}, {"counts_per_rev", "400"}, {"calibration_learns_per_update", "1"}}},
      {"edge_kalman", "edge_kalman", {{"counts_per_rev", "400"}}},
  };
  return all;
}

void BM_FullFifo(benchmark::State& state) {
  run_variant(state, full_fifo_variants(), full_fifo_stream());
}

// The calibrating variants of BM_FullFifo while their table is being learned: a new
// estimator (an empty table) every pass of the stream, created outside the timing. 500
// samples of 60 events learn each of the 400 edges about 5 times, short of the 8 that make it
// calibrated, so every update spends its whole learning budget (BM_FullFifo, whose table
// persists across passes, measures a learned table).
void BM_FullFifoLearning(benchmark::State& state) {
  static const std::vector<Variant> all{
      {"ts_calibrate", "time_stamping", {{"calibrate", "true"}, {"counts_per_rev", "400"}}},
      {"edge_kalman", "edge_kalman", {{"counts_per_rev", "400"}}},
  };
  const Variant& v = all[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(v.label);
  const auto& batches = full_fifo_stream();
  const auto create = [&] {
    return edgestamp::create_strategy(v.strategy, Axis{20e6, 1.0}, v.params.data(),
                                      v.params.size());
  };
  state.counters["allocs_per_update"] = allocations_per_update(*create(), batches);
  auto estimator = create();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator->update(batches[k].view()));
    if (++k == batches.size()) {
      state.PauseTiming();
      k = 0;
      estimator = create();
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}

void fit_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "m", "skip"});
  for (int skip : {0, 3}) {
    for (int m : {1, 2, 3}) {
      for (int n : {2, 3, 5, 8, 16, 32, 64}) {
        if (n >= m + 1) b->Args({n, m, skip});
      }
    }
  }
}

}  // namespace

BENCHMARK(BM_NaiveDirect);
BENCHMARK(BM_NaivePlugin);
BENCHMARK(BM_TimeStampingDirect)->Apply(fit_sizes);
BENCHMARK(BM_TimeStampingPlugin)->Args({5, 2, 0})->Args({5, 2, 3})->ArgNames({"n", "m", "skip"});
BENCHMARK(BM_StrategyDirect)->DenseRange(0, 5)->ArgName("variant");
BENCHMARK(BM_FullFifo)->DenseRange(0, 6)->ArgName("variant");
BENCHMARK(BM_FullFifoLearning)->DenseRange(0, 1)->ArgName("variant");

BENCHMARK_MAIN();
