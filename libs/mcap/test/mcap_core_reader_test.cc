// The independent reader: files our Writer made (zstd and uncompressed, with metadata) are read
// by Foxglove's official TypeScript MCAP implementation (@mcap/core, npm, under Debian's nodejs;
// tools/mcap_core_check.cjs), which checks the magic, every chunk's CRC, the summary's CRC and the
// data section's, reads every message through our chunk and message indexes, and reports per
// channel counts that must equal our WriterStats. A file corrupted on purpose must fail it, so
// the check is known to bite. The npm packages are installed into the build tree by the
// npm_install fixture (deploy/npm-install.sh).
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>

#include "mcap_core_check.h"
#include "sample_file.h"
#include "tentacle/mcap/writer.h"

namespace tentacle::mcap {
namespace {

tentacle::testing::McapCoreCheck RunCheck(const std::string& path) {
  return tentacle::testing::RunMcapCoreCheck(TENTACLE_NPM_DIR, TENTACLE_MCAP_CHECK, path);
}

class McapCoreReads : public ::testing::TestWithParam<Compression> {};

TEST_P(McapCoreReads, CountsCrcsAndSummaryAgreeWithOurWriter) {
  const std::string path = testing::TempPath("core.mcap");
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 16 * 1024;
  options.profile = "";
  options.library = "tentacle 0.1.0";
  const testing::SampleFile sample = testing::WriteSample(path, options, 5000);
  ASSERT_GT(sample.stats.chunks, 20u);

  const auto check = RunCheck(path);
  ASSERT_EQ(check.status, 0) << check.output;
  const auto json = nlohmann::json::parse(check.output);
  EXPECT_EQ(json.at("library"), "tentacle 0.1.0");
  EXPECT_EQ(json.at("chunk_indexes"), sample.stats.chunks);
  EXPECT_EQ(json.at("statistics").at("message_count"), sample.stats.messages);
  EXPECT_EQ(json.at("statistics").at("chunk_count"), sample.stats.chunks);
  const auto& counts = json.at("statistics").at("channel_message_counts");
  ASSERT_EQ(counts.size(), sample.stats.per_channel.size());
  const auto& channels = json.at("channels");
  ASSERT_EQ(channels.size(), 4u);
  for (const auto& [id, count] : sample.stats.per_channel) {
    const std::string key = std::to_string(id);
    EXPECT_EQ(counts.at(key), count) << "channel " << id;
    EXPECT_EQ(channels.at(key).at("stream_count"), count) << "channel " << id;
    EXPECT_EQ(channels.at(key).at("indexed_count"), count) << "channel " << id;
    EXPECT_EQ(channels.at(key).at("message_encoding"), "cdr");
  }
  EXPECT_EQ(channels.at("1").at("topic"), "tentacle/emg/raw");
  EXPECT_EQ(channels.at("1").at("metadata").at("type"), "tentacle::msg::EmgFrame");
  EXPECT_EQ(json.at("schemas").at("2").at("name"), "tentacle::msg::MotorState");
  EXPECT_EQ(json.at("schemas").at("2").at("encoding"), "omgidl");
  EXPECT_EQ(json.at("schemas").at("2").at("size"), std::string(testing::kMotorIdl).size());
  ASSERT_EQ(json.at("metadata").size(), sample.metadata.size());
  for (const auto& [name, values] : sample.metadata) {
    for (const auto& [key, value] : values) EXPECT_EQ(json.at("metadata").at(name).at(key), value);
  }
  ::unlink(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(NoneAndZstd, McapCoreReads,
                         ::testing::Values(Compression::kNone, Compression::kZstd));

// The file sample_file.h builds byte by byte in another writer's layout is valid for the official
// reader too, so our Reader's accepting it (mcap_test) means something.
TEST(McapCoreReads, ForeignLayoutIsValid) {
  const std::string path = testing::TempPath("core_foreign.mcap");
  testing::WriteBytes(path, testing::ForeignFile(true));
  const auto check = RunCheck(path);
  ASSERT_EQ(check.status, 0) << check.output;
  const auto json = nlohmann::json::parse(check.output);
  EXPECT_EQ(json.at("channels").at("7").at("stream_count"), 3);
  EXPECT_EQ(json.at("channels").at("7").at("indexed_count"), 3);
  EXPECT_EQ(json.at("statistics").at("message_count"), 3);
  EXPECT_EQ(json.at("metadata").at("session").at("user"), "bea");
  ::unlink(path.c_str());
}

// The control: one flipped byte in a chunk fails the independent check.
TEST(McapCoreReads, CorruptedFileFailsTheCheck) {
  const std::string path = testing::TempPath("core_bad.mcap");
  WriterOptions options;
  options.compression = Compression::kNone;
  options.chunk_size = 16 * 1024;
  testing::WriteSample(path, options, 2000);
  std::vector<std::uint8_t> bytes = testing::ReadBytes(path);
  bytes.at(bytes.size() / 3) ^= 0x40;
  testing::WriteBytes(path, bytes);
  const auto check = RunCheck(path);
  EXPECT_EQ(check.status, 1) << check.output;
  EXPECT_NE(check.output.find("mcap_core_check: "), std::string::npos) << check.output;
  ::unlink(path.c_str());
}

}  // namespace
}  // namespace tentacle::mcap
