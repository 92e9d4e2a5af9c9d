// update() is real-time code: after configuration it must not touch the heap. This binary
// replaces malloc for the whole process (operator new, Eigen and the dlopen'ed plugin all
// end up there) and counts the calls made while estimators run.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <vector>

#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "strategy_registry.hpp"

// ASan and TSan own malloc themselves; a second replacement here breaks their allocator (ASan
// aborts at start-up: "CHECK failed: asan_posix.cpp ... tsd_key_inited"). Under them the
// replacement is left out and every test below skips, saying so; the normal build counts.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define EDGESTAMP_SANITIZER_OWNS_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define EDGESTAMP_SANITIZER_OWNS_MALLOC 1
#endif
#endif

#define EDGESTAMP_SKIP_UNDER_SANITIZER()                                                      \
  do {                                                                                        \
    if (kSanitizerOwnsMalloc) {                                                               \
      GTEST_SKIP() << "allocation counting replaces malloc, which clashes with the "          \
                      "sanitizer's allocator (ASan/TSan build); it runs in the normal build"; \
    }                                                                                         \
  } while (false)

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#ifdef EDGESTAMP_SANITIZER_OWNS_MALLOC
constexpr bool kSanitizerOwnsMalloc = true;
#else
constexpr bool kSanitizerOwnsMalloc = false;

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note_allocation();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
}
#endif  // EDGESTAMP_SANITIZER_OWNS_MALLOC

namespace edgestamp {
namespace {

// A realistic stream: a sine with reversals, fast and slow parts, standstill at the peaks.
std::vector<sim::Batch> stream() {
  const sim::SineProfile profile(60.0, 3.0, 0.25);
  return sim::simulate_batches(profile, 1.0, sim::CardTiming{20e6, 1e3}, 2000);
}

long allocations_during_updates(Estimator& estimator, const std::vector<sim::Batch>& batches) {
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (const sim::Batch& batch : batches) sink += estimator.update(batch.view()).velocity;
  estimator.reset();
  for (const sim::Batch& batch : batches) sink += estimator.update(batch.view()).velocity;
  g_counting = false;
  EXPECT_TRUE(sink == sink);  // keeps the loop observable
  return g_allocations.load();
}

TEST(NoAllocation, TheCounterSeesAllocations) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  g_allocations = 0;
  g_counting = true;
  auto* leak_check = new std::vector<int>(100);
  g_counting = false;
  delete leak_check;
  EXPECT_GE(g_allocations.load(), 2);  // the vector object and its buffer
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
      EXPECT_EQ(allocations_during_updates(*estimator, batches), 0) << name;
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
    EXPECT_EQ(allocations_during_updates(*estimator, batches), 0) << params[0].key;
  }
  // A lost-event report takes the history's placeholder path.
  const std::vector<edgestamp_param> lossy = {
      {"skip", "auto"}, {"calibrate", "true"}, {"counts_per_rev", "400"}};
  auto estimator = create_strategy("time_stamping", axis, lossy.data(), lossy.size());
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (std::size_t k = 0; k < batches.size(); ++k) {
    Sample sample = batches[k].view();
    sample.overflow_count = k % 97 == 0 ? 3 : 0;
    sink += estimator->update(sample).velocity;
  }
  g_counting = false;
  EXPECT_TRUE(sink == sink);
  EXPECT_EQ(g_allocations.load(), 0);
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
    EXPECT_EQ(allocations_during_updates(*estimator, batches), 0) << config.name;
  }
  // edge_time reads register files on another path.
  auto edge_time = create_strategy("edge_time", axis, nullptr, 0);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (const sim::Batch& batch : batches) {
    Sample sample = batch.view();
    sample.flags = EDGESTAMP_SAMPLE_REGISTER_FILE;
    sink += edge_time->update(sample).velocity;
  }
  g_counting = false;
  EXPECT_TRUE(sink == sink);
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(NoAllocation, StrategiesThroughThePlugin) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis{20e6, 1.0};
  auto naive = library->create("naive", "naive_difference", axis, {});
  auto fitted = library->create("ts", "time_stamping", axis,
                                {{"events", "8"}, {"order", "3"}, {"skip", "1"}});
  EXPECT_EQ(allocations_during_updates(*naive, batches), 0);
  EXPECT_EQ(allocations_during_updates(*fitted, batches), 0);
}

TEST(NoAllocation, TrackingLoopAndEdgeTimeThroughThePlugin) {
  EDGESTAMP_SKIP_UNDER_SANITIZER();
  const auto batches = stream();
  const auto library = PluginLibrary::open(EDGESTAMP_PLUGIN_PATH);
  const Axis axis{20e6, 1.0};
  auto pll = library->create("pll", "pll", axis, {{"order", "3"}});
  auto edge_time = library->create("edge", "edge_time", axis, {});
  EXPECT_EQ(allocations_during_updates(*pll, batches), 0);
  EXPECT_EQ(allocations_during_updates(*edge_time, batches), 0);
}

}  // namespace
}  // namespace edgestamp
