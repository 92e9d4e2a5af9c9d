// dds.naming (issue 16): native stays the default; ros2 refuses a topic prefix that no ROS 2
// node could name (rmw_validate_full_topic_name's rules), with a one-line error, where Fast
// DDS would take it and `ros2 topic echo` would refuse it.
#include <gtest/gtest.h>

#include <string>

#include "edgestamp/config/config_node.hpp"
#include "edgestamp/config/dds_settings.hpp"
#include "expect_error.hpp"

namespace edgestamp {
namespace {

using test::expect_error;

DdsSettings dds_from(const std::string& dds_map) {
  return read_dds_settings(
      ConfigNode::from_string("dds: " + dds_map + "\n", "my.yaml").optional_child("dds"));
}

TEST(DdsNaming, NativeIsTheDefaultAndRos2RegistersKeylessTypes) {
  const DdsSettings native = dds_from("{}");
  EXPECT_EQ(native.naming, Naming::kNative);
  EXPECT_FALSE(native.keyless());
  const DdsSettings ros2 = dds_from("{naming: ros2}");
  EXPECT_EQ(ros2.naming, Naming::kRos2);
  EXPECT_TRUE(ros2.keyless());
  EXPECT_EQ(ros2.topic_prefix, "edgestamp/");  // ROS 2's /edgestamp/estimates
  EXPECT_TRUE(dds_from("{naming: ros2, zero_copy: true}").keyless());
  expect_error([] { dds_from("{naming: ros}"); },
               {"my.yaml:1: dds.naming: 'ros' is not one of: native, ros2"});
}

TEST(DdsNaming, Ros2RefusesATopicPrefixNoRos2NodeCouldName) {
  expect_error([] { dds_from("{naming: ros2, topic_prefix: edge-stamp/}"); },
               {"my.yaml:1: dds.topic_prefix: 'edge-stamp/': ROS 2 topic names allow letters, "
                "digits, '_' and '/' only, not '-' (naming: ros2)"});
  expect_error([] { dds_from("{naming: ros2, topic_prefix: /edgestamp/}"); },
               {"my.yaml:1: dds.topic_prefix: '/edgestamp/': starts with '/'"});
  expect_error([] { dds_from("{naming: ros2, topic_prefix: plant//}"); },
               {"my.yaml:1: dds.topic_prefix: 'plant//': '//'"});
  expect_error([] { dds_from("{naming: ros2, topic_prefix: plant/2nd_line/}"); },
               {"my.yaml:1: dds.topic_prefix: 'plant/2nd_line/': a ROS 2 topic name token "
                "starts with a digit"});
  expect_error([] { dds_from("{naming: ros2, topic_prefix: " + std::string(232, 'p') + "}"); },
               {"dds.topic_prefix: '",
                "232 characters: at most 231 (ROS 2 topic names are at "
                "most 247)"});
  // The key's order in the map does not matter: naming is read before the prefix is checked.
  expect_error([] { dds_from("{topic_prefix: a.b/, naming: ros2}"); }, {"not '.'"});
}

TEST(DdsNaming, Ros2AcceptsWhatRos2TopicNamesAllowAndNativeAcceptsMore) {
  for (const char* prefix : {"edgestamp/", "''", "plant_1/line2_", "_hidden/", "a/b/c/"}) {
    EXPECT_NO_THROW(dds_from(std::string("{naming: ros2, topic_prefix: ") + prefix + "}"))
        << prefix;
  }
  EXPECT_EQ(
      dds_from("{naming: ros2, topic_prefix: " + std::string(231, 'p') + "}").topic_prefix.size(),
      231u);
  // Fast DDS takes these; only a ROS 2 name could not hold them.
  for (const char* prefix : {"edge-stamp/", "/edgestamp/", "plant/2nd/"}) {
    EXPECT_NO_THROW(dds_from(std::string("{topic_prefix: ") + prefix + "}")) << prefix;
  }
}

}  // namespace
}  // namespace edgestamp
