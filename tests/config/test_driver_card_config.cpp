// card.type: driver in a configuration: the keys, where their errors point, and how the axes
// of a node map onto the axes of one card.
#include <gtest/gtest.h>
#include <linux/counter.h>

#include <cstring>
#include <string>

#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/encoder_identity.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "expect_error.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::expect_error;

const std::string kDriver = EDGESTAMP_TEST_CARD_DRIVER;

ConfigNode card_of(const std::string& card_yaml) {
  return ConfigNode::from_string("card:\n" + card_yaml, "drv.yaml").child("card");
}

TEST(DriverCardConfig, ADriverCardIsReadThroughItsDriver) {
  const auto card = make_card(card_of("  type: driver\n  driver: " + kDriver +
                                      "\n  parameters: {counts_per_sample: 1, samples: 3}\n"));
  EXPECT_EQ(card->properties().clock_hz, 1e6);
  RawBatch batch;
  int samples = 0;
  while (card->next(batch)) ++samples;
  EXPECT_EQ(samples, 3);
  EXPECT_EQ(batch.sample_count_raw, 2u);
}

TEST(DriverCardConfig, TheDriversParameterErrorPointsAtThatParametersLine) {
  expect_error(
      [] {
        make_card(card_of("  type: driver\n  driver: " + kDriver +
                          "\n  parameters:\n    mode: ok\n    speed: 3\n"));
      },
      {"drv.yaml:6: card.parameters.speed: card driver '", "speed: 3: not a parameter"});
}

TEST(DriverCardConfig, AMissingOrWrongDriverPointsAtTheDriverKey) {
  expect_error([] { make_card(card_of("  type: driver\n")); }, {"card.driver: missing"});
  expect_error([] { make_card(card_of("  type: driver\n  driver: " EDGESTAMP_PLUGIN_PATH "\n")); },
               {"drv.yaml:3: card.driver: card driver '", "is an estimator plugin"});
  expect_error(
      [] { make_card(card_of("  type: driver\n  driver: " EDGESTAMP_TEST_CARD_ABI99 "\n")); },
      {"drv.yaml:3: card.driver: ", "card ABI 99"});
}

TEST(DriverCardConfig, PacedByDriverWithADriverThatDoesNotPacePointsAtPacedBy) {
  expect_error(
      [] { make_card(card_of("  type: driver\n  driver: " + kDriver + "\n  paced_by: driver\n")); },
      {"drv.yaml:4: card.paced_by: driver, but card driver"});
}

TEST(DriverCardConfig, UnknownKeysAndNestedParametersAreRefused) {
  expect_error([] { make_card(card_of("  type: driver\n  driver: x.so\n  lines: 100\n")); },
               {"card.lines"});
  expect_error(
      [] {
        make_card(
            card_of("  type: driver\n  driver: " + kDriver + "\n  parameters: {mode: [ok]}\n"));
      },
      {"card.parameters.mode", "expected a single value"});
}

TEST(DriverCardConfig, DurationEndsTheCardAfterThatManySamplesOfItsRate) {
  const auto card = make_card(card_of("  type: driver\n  driver: " + kDriver +
                                      "\n  parameters: {rate_hz: 1000}\n  duration_s: 0.005\n"));
  RawBatch batch;
  int samples = 0;
  while (card->next(batch)) ++samples;
  EXPECT_EQ(samples, 5);
}

TEST(DriverCardConfig, PropertiesAndIdentityComeFromTheParametersWithoutOpening) {
  // open_error fails only open(): describe() answers, so a remote host can check its
  // estimators against a card it never opens.
  const ConfigNode card =
      card_of("  type: driver\n  driver: " + kDriver + "\n  parameters: {mode: open_error}\n");
  EXPECT_EQ(card_properties(card).counts_per_rev, 400.0);
  const std::string identity = encoder_identity(card);
  EXPECT_NE(identity.find("type=driver"), std::string::npos) << identity;
  EXPECT_NE(identity.find("mode=open_error"), std::string::npos) << identity;
  expect_error([&] { make_card(card); }, {"card.driver: ", "no such device"});
}

TEST(DriverCardConfig, NumberedAxesAreTheAxesOfOneCard) {
  const ConfigNode root = ConfigNode::from_string(
      "card:\n  type: driver\n  driver: " + kDriver +
          "\n  parameters: {axes: 2, samples: 2}\naxes: 2\nestimators: []\n",
      "drv.yaml");
  const RuntimeConfig config = load_runtime_config(root);
  ASSERT_EQ(config.axes.size(), 2u);
  auto axis0 = make_card(config.axes[0].card);
  auto axis1 = make_card(config.axes[1].card);
  RawBatch batch;
  while (axis0->next(batch)) {
    ASSERT_TRUE(axis1->next(batch));
  }
  EXPECT_EQ(axis0->statistics(), "fixture: 2 samples read");  // one read per sample
  // A third axis is beyond the card.
  const ConfigNode three =
      ConfigNode::from_string("card:\n  type: driver\n  driver: " + kDriver +
                                  "\n  parameters: {axes: 2}\naxes: 3\nestimators: []\n",
                              "drv.yaml");
  expect_error([&] { make_card(load_runtime_config(three).axes[2].card); },
               {"card.axis 2: the card has 2 axes (0..1)"});
}

// The in-tree Linux counter driver through the same path: a recorded stream of the kernel's
// struct counter_event, as a file, read by a card the config names.
TEST(DriverCardConfig, TheLinuxCounterDriverReadsARecordedStreamThroughTheHost) {
  test::TempDir dir;
  std::string bytes;
  for (std::uint64_t i = 1; i <= 6; ++i) {
    counter_event e;
    std::memset(&e, 0, sizeof e);
    e.timestamp = 1'000'000'000 + i * 400'000;  // an edge every 0.4 ms from t = 1 s
    e.value = i;
    e.watch.component.type = COUNTER_COMPONENT_COUNT;
    e.watch.component.scope = COUNTER_SCOPE_COUNT;
    e.watch.event = COUNTER_EVENT_CHANGE_OF_STATE;
    bytes.append(reinterpret_cast<const char*>(&e), sizeof e);
  }
  const std::string stream = dir.write("events.bin", bytes);
  const auto card =
      make_card(card_of(std::string("  type: driver\n  driver: ") + EDGESTAMP_CARD_LINUX_COUNTER +
                        "\n  parameters: {device: " + stream +
                        ", counts_per_rev: 400, rate_hz: 1000, sample_clock: stream}\n"));
  EXPECT_EQ(card->properties().clock_hz, 1e9);
  RawBatch batch;
  std::vector<std::uint64_t> counts;
  while (card->next(batch)) {
    for (const RawEvent& e : batch.events) {
      EXPECT_LE(e.ticks, batch.sample_ticks_raw);  // delivered with the sample after it
      counts.push_back(e.count);
    }
  }
  EXPECT_FALSE(card->stalled());
  EXPECT_EQ(counts, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6}));  // every edge, in order
  EXPECT_EQ(batch.sample_count_raw, 6u);
}

}  // namespace
}  // namespace edgestamp
