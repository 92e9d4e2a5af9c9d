// The Linux counter driver as a module of the card ABI: its one exported entry point, what
// it reports, and its refusals (every bad parameter, every path that is no counter).
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "linux_counter_support.hpp"

namespace edgestamp::test {
namespace {

Params valid_params() {
  Params params;
  params.set("device", "/nonexistent/counter0").set("counts_per_rev", "2000");
  params.set("rate_hz", "4000");
  return params;
}

std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    ++n;
  }
  return n;
}

TEST(LinuxCounterDriver, ExportsOnlyItsEntryPointWithTheAbisSizes) {
  const edgestamp_card_descriptor* driver = linux_counter_driver();
  ASSERT_NE(driver, nullptr);
  EXPECT_EQ(driver->abi_version, EDGESTAMP_CARD_ABI_VERSION);
  EXPECT_EQ(driver->descriptor_size, sizeof(edgestamp_card_descriptor));
  EXPECT_EQ(driver->properties_size, sizeof(edgestamp_card_properties));
  EXPECT_EQ(driver->sample_size, sizeof(edgestamp_card_sample));
  EXPECT_EQ(driver->event_size, sizeof(edgestamp_card_event));
  EXPECT_EQ(driver->param_size, sizeof(edgestamp_param));
  EXPECT_STREQ(driver->driver_name, "linux_counter");
  ASSERT_NE(driver->driver_version, nullptr);
  ASSERT_NE(driver->statistics, nullptr);
  for (const char* key :
       {"device ", "count ", "event ", "channel ", "counts_per_rev ", "counter_bits ", "rate_hz ",
        "fifo_depth ", "initial_count ", "initial_position_rad ", "sample_clock ", "watch "}) {
    // One line per key, each starting with it.
    EXPECT_NE(("\n" + std::string(driver->parameters)).find(std::string("\n") + key),
              std::string::npos)
        << key;
  }

  // The dynamic symbol table: the entry point and nothing else of ours.
  FILE* nm = popen("nm -D --defined-only '" EDGESTAMP_CARD_LINUX_COUNTER "'", "r");
  ASSERT_NE(nm, nullptr);
  std::set<std::string> exported;
  char line[512];
  while (std::fgets(line, sizeof line, nm) != nullptr) {
    char type = 0;
    char name[400] = "";
    if (std::sscanf(line, "%*s %c %399s", &type, name) == 2 && type >= 'A' && type <= 'Z') {
      exported.insert(name);
    }
  }
  ASSERT_EQ(pclose(nm), 0);
  EXPECT_EQ(exported, std::set<std::string>{"edgestamp_card_v1"});
}

TEST(LinuxCounterDriver, DescribeReportsTheCardFromItsParametersAloneWithoutOpeningIt) {
  Params params = valid_params();
  params.set("counter_bits", "16").set("fifo_depth", "64").set("initial_position_rad", "1.5");
  edgestamp_card_properties p{};
  char error[256] = "";
  ASSERT_EQ(
      linux_counter_driver()->describe(params.data(), params.size(), 0, &p, error, sizeof error), 0)
      << error;
  EXPECT_EQ(p.axis_count, 1u);
  EXPECT_EQ(p.counter_bits, 16u);
  EXPECT_EQ(p.timestamp_bits, 64u);
  EXPECT_EQ(p.fifo_depth, 64u);
  EXPECT_EQ(p.flags, 0u);  // host-paced, no skip, no truth
  EXPECT_EQ(p.reserved, 0u);
  EXPECT_EQ(p.clock_hz, 1e9);
  EXPECT_EQ(p.rate_hz, 4000.0);
  EXPECT_EQ(p.counts_per_rev, 2000.0);
  EXPECT_EQ(p.initial_position_rad, 1.5);

  EXPECT_NE(
      linux_counter_driver()->describe(params.data(), params.size(), 1, &p, error, sizeof error),
      0);
  EXPECT_STREQ(error, "axis 1: linux_counter serves one axis (axis 0)");
}

struct BadParameter {
  const char* key;
  const char* value;  // nullptr: the key is left out
  const char* message;
};

TEST(LinuxCounterDriver, EveryBadParameterIsRefusedWithOneLineNamingTheKey) {
  const BadParameter cases[] = {
      {"device", nullptr,
       "device: required (a Generic Counter device such as /dev/counter0, or a FIFO or file of "
       "recorded struct counter_event records)"},
      {"device", "", "device: empty path"},
      {"counts_per_rev", nullptr,
       "counts_per_rev: required (counts of one revolution, e.g. 4 x lines)"},
      {"counts_per_rev", "-4", "counts_per_rev: -4: must be a positive number"},
      {"counts_per_rev", "0", "counts_per_rev: 0: must be a positive number"},
      {"counts_per_rev", "nan", "counts_per_rev: nan: must be a positive number"},
      {"counts_per_rev", "inf", "counts_per_rev: inf: must be a positive number"},
      {"counts_per_rev", "4x", "counts_per_rev: 4x: must be a positive number"},
      {"counts_per_rev", "", "counts_per_rev: : must be a positive number"},
      {"rate_hz", nullptr,
       "rate_hz: required (the controller rate the card node reads the card at)"},
      {"rate_hz", "0", "rate_hz: 0: must be a number in (0, 1e6]"},
      {"rate_hz", "-1000", "rate_hz: -1000: must be a number in (0, 1e6]"},
      {"rate_hz", "2e6", "rate_hz: 2e6: must be a number in (0, 1e6]"},
      {"counter_bits", "24", "counter_bits: 24: must be 16, 32 or 64"},
      {"fifo_depth", "0", "fifo_depth: 0: must be an integer in [1, 65536]"},
      {"fifo_depth", "65537", "fifo_depth: 65537: must be an integer in [1, 65536]"},
      {"fifo_depth", "1.5", "fifo_depth: 1.5: must be an integer in [1, 65536]"},
      {"fifo_depth", "-1", "fifo_depth: -1: must be an integer in [1, 65536]"},
      {"count", "256", "count: 256: must be an integer in [0, 255]"},
      {"channel", "300", "channel: 300: must be an integer in [0, 255]"},
      {"event", "edge",
       "event: edge: must be overflow, underflow, overflow_underflow, threshold, index, "
       "change_of_state, capture or an event number in [0, 255]"},
      {"event", "256",
       "event: 256: must be overflow, underflow, overflow_underflow, threshold, index, "
       "change_of_state, capture or an event number in [0, 255]"},
      {"initial_count", "-1",
       "initial_count: -1: must be an integer in [0, 4294967295] "
       "(counter_bits 32)"},
      {"initial_position_rad", "nan", "initial_position_rad: nan: must be a finite number"},
      {"sample_clock", "wall", "sample_clock: wall: must be monotonic or stream"},
      {"watch", "maybe", "watch: maybe: must be auto, on or off"},
      {"infer_lost", "yes", "infer_lost: yes: must be off or on"},
      {"frobnicate", "1",
       "frobnicate: unknown parameter of linux_counter (known: device, count, event, channel, "
       "counts_per_rev, counter_bits, rate_hz, fifo_depth, initial_count, "
       "initial_position_rad, sample_clock, watch, infer_lost)"},
  };
  const edgestamp_card_descriptor* driver = linux_counter_driver();
  for (const BadParameter& bad : cases) {
    SCOPED_TRACE(std::string(bad.key) + " = " + (bad.value ? bad.value : "(missing)"));
    Params params = valid_params();
    if (bad.value == nullptr) {
      params.erase(bad.key);
    } else {
      params.set(bad.key, bad.value);
    }
    edgestamp_card_properties p{};
    char error[512] = "";
    EXPECT_NE(driver->describe(params.data(), params.size(), 0, &p, error, sizeof error), 0);
    EXPECT_EQ(std::string(error), bad.message);
    EXPECT_EQ(std::string(error).find('\n'), std::string::npos);
    // open() refuses it the same way, before touching the device.
    Card card(driver, params);
    EXPECT_EQ(card.get(), nullptr);
    EXPECT_EQ(card.error(), bad.message);
  }

  // The counter's width bounds initial_count; a key given twice is refused.
  Params narrow = valid_params();
  narrow.set("counter_bits", "16").set("initial_count", "65536");
  Card card(driver, narrow);
  EXPECT_EQ(card.error(),
            "initial_count: 65536: must be an integer in [0, 65535] (counter_bits 16)");
  Params twice = valid_params();
  twice.append("count", "1").append("count", "2");
  Card card2(driver, twice);
  EXPECT_EQ(card2.error(), "count: given twice");
  // A truncated message never overruns the caller's buffer.
  char tiny[8] = "xxxxxxx";
  EXPECT_EQ(driver->open(twice.data(), twice.size(), tiny, sizeof tiny), nullptr);
  EXPECT_STREQ(tiny, "count: ");
}

TEST(LinuxCounterDriver, APathThatIsNoCounterIsRefusedWithOneLineNamingIt) {
  TempDir dir;
  const std::string file = dir.file("events.bin");
  std::fclose(std::fopen(file.c_str(), "w"));
  const std::string directory = dir.file("");
  struct Case {
    std::string device;
    std::string watch;
    std::string message;
  };
  const Case cases[] = {
      {"/nonexistent-edgestamp/counter9", "auto",
       "device: /nonexistent-edgestamp/counter9: cannot open: No such file or directory"},
      {directory, "auto",
       "device: " + directory +
           ": is a directory, not a counter character device, a FIFO or a file of recorded "
           "events"},
      // A character device that is no Generic Counter refuses the watch.
      {"/dev/null", "auto",
       "device: /dev/null: COUNTER_ADD_WATCH_IOCTL (count 0, event change_of_state (5), "
       "channel 0): Inappropriate ioctl for device: not a Generic Counter device, or it has no "
       "such count, event or channel"},
      // The count at open comes from sysfs only for a counter character device.
      {file, "auto", "initial_count: sysfs: " + file + " is not a character device"},
      {"/dev/null", "off",
       "initial_count: sysfs: cannot read /sys/dev/char/1:3/count0/count: No such file or "
       "directory (give the count as a number)"},
      {file, "on",
       "watch: on: " + file +
           " is not a character device (a FIFO or file is a recorded stream: watch auto or "
           "off)"},
  };
  const std::size_t descriptors = open_descriptors();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.device);
    Params params = valid_params();
    params.set("device", c.device).set("watch", c.watch);
    if (c.message.rfind("initial_count", 0) == 0) params.set("initial_count", "sysfs");
    Card card(linux_counter_driver(), params);
    EXPECT_EQ(card.get(), nullptr);
    EXPECT_EQ(card.error(), c.message);
  }
  EXPECT_EQ(open_descriptors(), descriptors);  // nothing leaked on the way out
}

TEST(LinuxCounterDriver, ReadRefusesAnotherAxisCountAndMissingEventStorage) {
  TempDir dir;
  const std::string file = dir.file("empty.bin");
  std::fclose(std::fopen(file.c_str(), "w"));
  Params params = valid_params();
  params.set("device", file);
  const edgestamp_card_descriptor* driver = linux_counter_driver();
  Card card(driver, params);
  ASSERT_NE(card.get(), nullptr) << card.error();
  edgestamp_card_sample samples[2]{};
  edgestamp_card_event events[4]{};
  samples[0].events = events;
  samples[0].event_capacity = 4;
  char error[256] = "";
  EXPECT_EQ(driver->read(card.get(), 0, samples, 2, error, sizeof error),
            EDGESTAMP_CARD_READ_ERROR);
  EXPECT_STREQ(error, "read: axis_count 2: this card has 1 axis");
  samples[0].events = nullptr;
  EXPECT_EQ(driver->read(card.get(), 0, samples, 1, error, sizeof error),
            EDGESTAMP_CARD_READ_ERROR);
  EXPECT_STREQ(error, "read: null events with a non-zero event_capacity");
  // An empty recording ends at once, under either clock.
  samples[0].events = events;
  EXPECT_EQ(driver->read(card.get(), 0, samples, 1, error, sizeof error), EDGESTAMP_CARD_READ_END);
  const std::string statistics = card.statistics();
  EXPECT_EQ(statistics.rfind("linux_counter " + file + ": 0 samples, 0 records", 0), 0u)
      << statistics;
}

}  // namespace
}  // namespace edgestamp::test
