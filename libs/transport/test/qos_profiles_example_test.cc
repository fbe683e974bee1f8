// The shipped example profile (deploy/qos/overrides-example.xml) loads and overrides the raw EMG
// deadline. Its own binary: XML profiles are process-wide.
#include <gtest/gtest.h>

#include "tentacle/transport/node.h"

namespace tentacle::transport {
namespace {

TEST(QosProfilesExample, OverridesRawEmgDeadline) {
  NodeOptions options;
  options.name = "profiles-example";
  options.domain_id = 63;
  options.publish_health = false;
  options.profiles_file = std::string(TENTACLE_SOURCE_DIR) + "/deploy/qos/overrides-example.xml";
  Node node(options);
  auto writer = node.CreateWriter<msg::EmgFrame>(topic::kEmgRaw);
  auto reader = node.CreateReader<msg::EmgFrame>(topic::kEmgRaw,
                                                 [](const msg::EmgFrame&, const ReceiveInfo&) {});
  EXPECT_DOUBLE_EQ(writer->qos().deadline_ms, 4.0);
  EXPECT_DOUBLE_EQ(reader->qos().deadline_ms, 4.0);
  EXPECT_EQ(writer->qos().history_depth, 100);
  EXPECT_EQ(writer->qos().liveliness, Liveliness::kManualByTopic);
  EXPECT_DOUBLE_EQ(writer->qos().lease_ms, 200.0);
  EXPECT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));
}

}  // namespace
}  // namespace tentacle::transport
