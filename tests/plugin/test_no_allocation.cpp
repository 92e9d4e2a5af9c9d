// update() is real-time code: after configuration it must not touch the heap. This binary
// links edgestamp_allocation_counter, which replaces malloc for the whole process (operator
// new, Eigen and the dlopen'ed plugin all end up there), and counts the calls made while
// estimators run.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "allocation_counter.hpp"
#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "edgestamp/sim/simulated_card.hpp"
#include "strategy_registry.hpp"

#define EDGESTAMP_SKIP_UNDER_SANITIZER()                                                      \
  do {                                                                                        \
    if (!edgestamp::allocation_counting()) {                                                  \
      GTEST_SKIP() << "allocation counting replaces malloc, which clashes with the "          \
                      "sanitizer's allocator (ASan/TSan build); it runs in the normal build"; \
    }                                                                                         \
  } while (false)

namespace edgestamp {
namespace {

// A realistic stream: a sine with reversals, fast and slow parts, standstill at the peaks.
std::vector<sim::Batch> stream() {
  const sim::SineProfile profile(60.0, 3.0, 0.25);
  return sim::simulate_batches(profile, 1.0, sim::CardTiming{20e6, 1e3}, 2000);
}

// Heap allocations, of any thread, while `run` runs.
template <typename Run>
std::uint64_t allocations_during(Run run) {
  const std::uint64_t before = allocations();
  run();
  return allocations() - before;
}

std::uint64_t allocations_during_updates(Estimator& estimator,
                                         const std::vector<sim::Batch>& batches) {
  double sink = 0.0;
  const std::uint64_t n = allocations_during([&] {
    for (const sim::Batch& batch : batches) sink += estimator.update(batch.view()).velocity;
    estimator.reset();
    for (const sim::Batch& batch : batches) sink += estimator.update(batch.view()).velocity;
  });
  EXPECT_TRUE(sink == sink);  // keeps the loop observable
  return n;
}

TEST(NoAllocation, TheCounterSeesAllocations) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  // volatile: the compiler may leave out a new/delete pair it sees whole ([expr.new]), and
  // then there would be nothing to count.
  std::vector<int>* volatile leak_check = nullptr;
  const std::uint64_t n = allocations_during([&] { leak_check = new std::vector<int>(100); });
  delete leak_check;
  EXPECT_GE(n, 2u);  // the vector object and its buffer
}

TEST(NoAllocation, StrategiesCalledDirectly) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const Axis axis{20e6, 1.0};
  const std::vector<std::vector<edgestamp_param>> configs = {
      {}, {{"events", "5"}, {"order", "2"}, {"skip", "3"}}, {{"events", "64"}, {"order", "4"}}};
  for (const auto& params : configs) {
    for (const char* name : {"naive_difference", "time_stamping"}) {
      if (std::string(name) == "naive_difference" && !params.empty()) continue;
      auto estimator = create_strategy(name, axis, params.data(), params.size());
      ASSERT_TRUE(estimator);
      EXPECT_EQ(allocations_during_updates(*estimator, batches), 0u) << name;
    }
  }
}

TEST(NoAllocation, AutoSkipAndCalibrationCalledDirectly) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const Axis axis{20e6, 1.0};
  const std::vector<std::vector<edgestamp_param>> configs = {
      {{"skip", "auto"}},
      {{"skip", "auto"}, {"max_skip", "1000"}, {"events", "64"}, {"order", "4"}},
      {{"calibrate", "true"}, {"counts_per_rev", "64"}, {"calibration_events", "129"}},
      {{"skip", "auto"}, {"calibrate", "true"}, {"counts_per_rev", "400"}}};
  for (const auto& params : configs) {
    auto estimator = create_strategy("time_stamping", axis, params.data(), params.size());
    ASSERT_TRUE(estimator);
    EXPECT_EQ(allocations_during_updates(*estimator, batches), 0u) << params[0].key;
  }
  // A lost-event report takes the history's placeholder path.
  const std::vector<edgestamp_param> lossy = {
      {"skip", "auto"}, {"calibrate", "true"}, {"counts_per_rev", "400"}};
  auto estimator = create_strategy("time_stamping", axis, lossy.data(), lossy.size());
  double sink = 0.0;
  EXPECT_EQ(allocations_during([&] {
              for (std::size_t k = 0; k < batches.size(); ++k) {
                Sample sample = batches[k].view();
                sample.overflow_count = k % 97 == 0 ? 3 : 0;
                sink += estimator->update(sample).velocity;
              }
            }),
            0u);
  EXPECT_TRUE(sink == sink);
}

TEST(NoAllocation, TrackingLoopAndEdgeTimeCalledDirectly) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const Axis axis{20e6, 1.0};
  struct Config {
    const char* name;
    std::vector<edgestamp_param> params;
  };
  const std::vector<Config> configs = {{"pll", {}},
                                       {"pll", {{"order", "3"}, {"bandwidth_hz", "50"}}},
                                       {"edge_time", {}},
                                       {"edge_time", {{"timeout_s", "0.01"}}}};
  for (const Config& config : configs) {
    auto estimator = create_strategy(config.name, axis, config.params.data(), config.params.size());
    ASSERT_TRUE(estimator);
    EXPECT_EQ(allocations_during_updates(*estimator, batches), 0u) << config.name;
  }
  // edge_time reads register files on another path.
  auto edge_time = create_strategy("edge_time", axis, nullptr, 0);
  double sink = 0.0;
  EXPECT_EQ(allocations_during([&] {
              for (const sim::Batch& batch : batches) {
                Sample sample = batch.view();
                sample.flags = EDGESTAMP_SAMPLE_REGISTER_FILE;
                sink += edge_time->update(sample).velocity;
              }
            }),
            0u);
  EXPECT_TRUE(sink == sink);
}

TEST(NoAllocation, StrategiesThroughThePlugin) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis{20e6, 1.0};
  auto naive = library->create("naive", "naive_difference", axis, {});
  auto fitted = library->create("ts", "time_stamping", axis,
                                {{"events", "8"}, {"order", "3"}, {"skip", "1"}});
  EXPECT_EQ(allocations_during_updates(*naive, batches), 0u);
  EXPECT_EQ(allocations_during_updates(*fitted, batches), 0u);
}

TEST(NoAllocation, TrackingLoopAndEdgeTimeThroughThePlugin) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis{20e6, 1.0};
  auto pll = library->create("pll", "pll", axis, {{"order", "3"}});
  auto edge_time = library->create("edge", "edge_time", axis, {});
  EXPECT_EQ(allocations_during_updates(*pll, batches), 0u);
  EXPECT_EQ(allocations_during_updates(*edge_time, batches), 0u);
}

// The Kalman filter on the edges: typical stream and a full 64-event FIFO every sample,
// created directly and through the plugin, with calibration (the default) and without.
TEST(NoAllocation, EdgeKalmanDirectAndThroughThePlugin) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto typical = stream();
  const sim::PolynomialProfile fast({0.3, 60000.0, 3000.0});  // 60 to 63 events a sample
  const auto full_fifo = sim::simulate_batches(fast, 1.0, sim::CardTiming{20e6, 1e3}, 300);
  const Axis axis{20e6, 1.0};
  const std::vector<std::vector<edgestamp_param>> configs = {
      {{"counts_per_rev", "400"}},
      {{"calibrate", "false"}},
      {{"models", "1"}, {"counts_per_rev", "400"}}};
  for (const auto& params : configs) {
    auto direct = create_strategy("edge_kalman", axis, params.data(), params.size());
    ASSERT_TRUE(direct);
    EXPECT_EQ(allocations_during_updates(*direct, typical), 0u) << params[0].key;
    EXPECT_EQ(allocations_during_updates(*direct, full_fifo), 0u) << params[0].key;
  }
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  auto plugged = library->create("kf", "edge_kalman", axis, {{"counts_per_rev", "400"}});
  EXPECT_EQ(allocations_during_updates(*plugged, typical), 0u);
  EXPECT_EQ(allocations_during_updates(*plugged, full_fifo), 0u);
}

// The host's real-time path below the DDS checks: register decoding and the per-axis chain
// (decode, every estimator through the plugin, the position offset), on a simulated card's
// raw 16-bit registers with wraps, in its steady state and across a restart.
TEST(NoAllocation, RegisterDecoderAndAxisChainOnRawRegisters) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  SimulatedCardSettings settings;
  settings.duration_s = 2.0;
  settings.widths = {16, 16};
  settings.errors.seed = 3;
  SimulatedCard card(settings, std::make_shared<sim::SineProfile>(6.0, 2.0, 0.0));
  std::vector<RawBatch> batches;
  for (RawBatch batch; card.next(batch);) batches.push_back(batch);
  ASSERT_EQ(batches.size(), 2000u);

  const auto plugin = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis = estimator_axis(card.properties());
  std::vector<std::unique_ptr<Estimator>> estimators;
  estimators.push_back(plugin->create("naive", "naive_difference", axis, {}));
  estimators.push_back(plugin->create("ts", "time_stamping", axis, {{"skip", "auto"}}));
  estimators.push_back(plugin->create("cal", "time_stamping", axis, {{"calibrate", "true"}}));
  estimators.push_back(plugin->create("pll", "pll", axis, {{"order", "3"}}));
  estimators.push_back(plugin->create("edge", "edge_time", axis, {}));
  AxisChain chain(card.properties(), std::move(estimators));
  std::vector<Estimate> out(chain.size());
  RegisterDecoder decoder(card.properties().widths);
  std::vector<Event> events(kMaxFitEvents);

  double sink = 0.0;
  const std::uint64_t n = allocations_during([&] {
    for (const RawBatch& b : batches) {
      const Sample sample =
          decoder.decode(b.sample_ticks_raw, b.sample_count_raw, b.events.data(), b.events.size(),
                         events.data(), events.size(), b.overflow_count);
      sink += static_cast<double>(sample.sample_count);
    }
    for (const RawBatch& b : batches) {
      chain.update(raw_sample(b), out);
      sink += out[0].velocity;
    }
    chain.resume();
    for (const RawBatch& b : batches) {
      chain.update(raw_sample(b), out);
      sink += out[0].velocity;
    }
    chain.start(0.0);
    for (const RawBatch& b : batches) {
      chain.update(raw_sample(b), out);
      sink += out[2].velocity;
    }
  });
  EXPECT_TRUE(sink == sink);
  EXPECT_EQ(n, 0u);
}

// The card node's read of a card, through the driver ABI: a driver library's and an in-tree
// card's. Buffers are sized at the first sample; no sample after it allocates.
TEST(NoAllocation, CardReadsThroughTheDriverAbi) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  SimulatedCardSettings settings;
  settings.duration_s = 2.0;
  settings.errors.seed = 3;
  const auto in_tree = as_driver_card(
      std::make_unique<SimulatedCard>(settings, std::make_shared<sim::SineProfile>(6.0, 2.0, 0.0)));
  const auto library = open_driver_card(EDGESTAMP_TEST_CARD_DRIVER, {{"axes", "1"}}, {});
  for (CounterCard* card : {in_tree.get(), library.get()}) {
    RawBatch batch;
    std::size_t events = 0;
    for (int k = 0; k < 100; ++k) ASSERT_TRUE(card->next(batch));  // storage grows here
    const std::uint64_t n = allocations_during([&] {
      for (int k = 0; k < 1800; ++k) {
        if (!card->next(batch)) break;
        events += batch.events.size();
      }
    });
    EXPECT_GT(events, 1000u);
    EXPECT_EQ(n, 0u);
  }
}

}  // namespace
}  // namespace edgestamp
