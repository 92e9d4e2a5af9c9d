// What the configuration loader does with files that are not configurations, and the DDS
// settings that Fast DDS would accept and then deliver nothing with.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <string>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/dds_settings.hpp"
#include "expect_error.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::expect_error;
using test::TempDir;

TEST(ConfigFiles, ADirectoryIsRefusedNamingIt) {
  TempDir dir;
  expect_error([&] { ConfigNode::load_file(dir.path().string()); },
               {dir.path().string() + ": is a directory, not a configuration file"});
}

// Before: YAML::LoadFile blocked in open() until a writer appeared, for ever.
TEST(ConfigFiles, AFifoIsRefusedWithoutWaitingForAWriter) {
  TempDir dir;
  const std::string fifo = (dir.path() / "config.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto done = std::async(std::launch::async,
                         [&] { return test::error_message([&] { ConfigNode::load_file(fifo); }); });
  ASSERT_EQ(done.wait_for(std::chrono::seconds(5)), std::future_status::ready)
      << "load_file of a FIFO blocks";
  const std::string message = done.get();
  EXPECT_NE(message.find(fifo + ": is not a regular file"), std::string::npos) << message;
}

TEST(ConfigFiles, ADeviceIsRefusedNotReadForEver) {
  expect_error([] { ConfigNode::load_file("/dev/zero"); }, {"/dev/zero: is not a regular file"});
}

// A sparse 2 GB file is refused from its size, before a byte of it is read.
TEST(ConfigFiles, AHugeFileIsRefusedFromItsSize) {
  TempDir dir;
  const std::string path = dir.write("big.yaml", "card: {}\n");
  ASSERT_EQ(::truncate(path.c_str(), off_t{2} << 30), 0);
  expect_error([&] { ConfigNode::load_file(path); },
               {path + ": 2147483648 bytes: a configuration file is at most 16 MiB"});
}

TEST(ConfigFiles, AMissingFileSaysWhy) {
  expect_error([] { ConfigNode::load_file("/nonexistent/x.yaml"); },
               {"/nonexistent/x.yaml: cannot open the configuration file: No such file"});
}

DdsSettings dds_from(const std::string& dds_map) {
  return read_dds_settings(
      ConfigNode::from_string("dds: " + dds_map + "\n", "my.yaml").optional_child("dds"));
}

TEST(DdsSettingsChecks, AUdpInterfaceThatIsNotAnAddressOfThisMachineIsRefused) {
  expect_error([] { dds_from("{transport: udp, interfaces: [10.254.253.252]}"); },
               {"my.yaml:1: dds.interfaces: '10.254.253.252' is not an address of this machine",
                "127.0.0.1"});
  expect_error([] { dds_from("{transport: udp, interfaces: [eth0]}"); },
               {"my.yaml:1: dds.interfaces: 'eth0' is not an IPv4 address"});
  expect_error([] { dds_from("{transport: udp, peers: [300.1.1.1]}"); },
               {"my.yaml:1: dds.peers: '300.1.1.1' is not an IPv4 address"});
  EXPECT_EQ(
      dds_from("{transport: udp, interfaces: [127.0.0.1], peers: [127.0.0.1]}").interfaces.size(),
      1u);
}

TEST(DdsSettingsChecks, ATopicPrefixTooLongOrWithSpacesIsRefused) {
  expect_error([] { dds_from("{topic_prefix: " + std::string(300, 'p') + "}"); },
               {"my.yaml:1: dds.topic_prefix: 300 characters: at most 240"});
  expect_error([] { dds_from("{topic_prefix: 'a b/'}"); },
               {"my.yaml:1: dds.topic_prefix: must be printable ASCII without spaces"});
  EXPECT_EQ(dds_from("{topic_prefix: " + std::string(240, 'p') + "}").topic_prefix.size(), 240u);
}

}  // namespace
}  // namespace edgestamp
