// The MCAP library end to end: round trips with and without zstd, the summary and the indexes
// checked by a walk of the bytes independent of the Reader, files cut at every byte of their last
// chunk refused with the offset named and recovered with every intact chunk, corrupted CRCs and
// lying indexes named, foreign files, and the errors of an unwritable path and a full disk.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "sample_file.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/mcap/recover.h"
#include "tentacle/mcap/writer.h"

namespace tentacle::mcap {
namespace {

using testing::ReadBytes;
using testing::SampleFile;
using testing::TempPath;
using testing::WriteBytes;
using testing::WriteSample;

std::uint64_t U64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b.at(at + static_cast<std::size_t>(i));
  return v;
}
std::uint32_t U32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | b.at(at + static_cast<std::size_t>(i));
  return v;
}
std::uint16_t U16(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint16_t>(b.at(at) | (b.at(at + 1) << 8));
}
void PutU32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b.at(at + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
}
void PutU64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    b.at(at + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
}

// The file's records, walked from the bytes by the spec alone (no library code).
struct Record {
  std::uint8_t op = 0;
  std::size_t offset = 0, length = 0;  // of the opcode; of the content
};
std::vector<Record> Walk(const std::vector<std::uint8_t>& b) {
  std::vector<Record> records;
  for (std::size_t at = 8; at + 9 <= b.size() - 8;) {
    records.push_back({b[at], at, static_cast<std::size_t>(U64(b, at + 1))});
    at += 9 + records.back().length;
  }
  return records;
}
std::size_t FooterAt(const std::vector<std::uint8_t>& b) { return b.size() - 8 - 29; }
const Record& Find(const std::vector<Record>& records, std::uint8_t op, int nth = 0) {
  for (const Record& r : records) {
    if (r.op == op && nth-- == 0) return r;
  }
  throw std::runtime_error("no record of that opcode");
}

struct ChunkIndex {
  std::uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0;
  std::map<std::uint16_t, std::uint64_t> indexes;
};
std::vector<ChunkIndex> ChunkIndexes(const std::vector<std::uint8_t>& b) {
  std::vector<ChunkIndex> out;
  for (const Record& r : Walk(b)) {
    if (r.op != 0x08) continue;
    std::size_t at = r.offset + 9;
    ChunkIndex c;
    c.start = U64(b, at);
    c.end = U64(b, at + 8);
    c.offset = U64(b, at + 16);
    c.length = U64(b, at + 24);
    const std::uint32_t map_bytes = U32(b, at + 32);
    for (std::size_t k = 0; k < map_bytes; k += 10) {
      c.indexes[U16(b, at + 36 + k)] = U64(b, at + 38 + k);
    }
    c.index_length = U64(b, at + 36 + map_bytes);
    out.push_back(c);
  }
  return out;
}

std::vector<testing::SampleMessage> ReadAll(const Reader& reader) {
  std::vector<testing::SampleMessage> out;
  reader.ForEachMessage([&](const MessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time,
                   std::vector<std::uint8_t>(m.data, m.data + m.size)});
    return true;
  });
  return out;
}

void ExpectSameMessages(const std::vector<testing::SampleMessage>& got,
                        const std::vector<testing::SampleMessage>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].channel, want[i].channel) << i;
    ASSERT_EQ(got[i].sequence, want[i].sequence) << i;
    ASSERT_EQ(got[i].log_time, want[i].log_time) << i;
    ASSERT_EQ(got[i].publish_time, want[i].publish_time) << i;
    ASSERT_EQ(got[i].data, want[i].data) << i;
  }
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const McapError& e) {
    return e.what();
  }
  return "(no error)";
}

WriterOptions Options(Compression compression, std::size_t chunk_size) {
  WriterOptions options;
  options.compression = compression;
  options.chunk_size = chunk_size;
  return options;
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<Compression, std::size_t>> {};

TEST_P(RoundTrip, ReaderGetsBackEverythingWritten) {
  const auto [compression, chunk_size] = GetParam();
  const std::string path = TempPath("roundtrip.mcap");
  const SampleFile sample = WriteSample(path, Options(compression, chunk_size), 3000);
  EXPECT_EQ(sample.stats.messages, 3000u);
  EXPECT_GT(sample.stats.chunks, chunk_size < 100000 ? 10u : 0u);

  const Reader reader(path);
  ASSERT_TRUE(reader.has_summary());
  EXPECT_EQ(reader.library(), "tentacle");
  ASSERT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.schemas().at(1).name, "tentacle::msg::EmgFrame");
  EXPECT_EQ(reader.schemas().at(1).encoding, "omgidl");
  EXPECT_EQ(reader.schemas().at(1).data, testing::kEmgIdl);
  ASSERT_EQ(reader.channels().size(), 4u);
  EXPECT_EQ(reader.channels().at(2).topic, "tentacle/actuation/motor_state");
  EXPECT_EQ(reader.channels().at(2).schema_id, 2);
  EXPECT_EQ(reader.channels().at(2).message_encoding, "cdr");
  EXPECT_EQ(reader.channels().at(2).metadata.at("type"), "tentacle::msg::MotorState");
  EXPECT_EQ(reader.channels().at(4).schema_id, 0);

  const Statistics* stats = reader.statistics();
  ASSERT_NE(stats, nullptr);
  EXPECT_EQ(stats->message_count, sample.stats.messages);
  EXPECT_EQ(stats->chunk_count, sample.stats.chunks);
  EXPECT_EQ(stats->schema_count, 2);
  EXPECT_EQ(stats->channel_count, 4u);
  EXPECT_EQ(stats->metadata_count, 2u);
  EXPECT_EQ(stats->channel_message_counts, sample.stats.per_channel);
  EXPECT_EQ(stats->channel_message_counts.at(4), 0u);
  EXPECT_EQ(stats->message_start_time, sample.messages.front().log_time);
  EXPECT_EQ(stats->message_end_time, sample.messages.back().log_time);

  ASSERT_EQ(reader.metadata().size(), 2u);
  for (const auto& [name, values] : reader.metadata()) EXPECT_EQ(values, sample.metadata.at(name));
  ExpectSameMessages(ReadAll(reader), sample.messages);

  // Stopping early stops.
  int seen = 0;
  reader.ForEachMessage([&](const MessageView&) { return ++seen < 10; });
  EXPECT_EQ(seen, 10);
  // The same bytes from memory.
  const Reader again(ReadBytes(path), "memory");
  EXPECT_EQ(again.statistics()->channel_message_counts, sample.stats.per_channel);
  ::unlink(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    NoneAndZstd, RoundTrip,
    ::testing::Combine(::testing::Values(Compression::kNone, Compression::kZstd),
                       ::testing::Values(std::size_t{2048}, std::size_t{1} << 20)));

TEST(Writer, ZstdChunksAreSmaller) {
  const std::string none = TempPath("none.mcap"), zstd = TempPath("zstd.mcap");
  const auto a = WriteSample(none, Options(Compression::kNone, 64 * 1024), 5000);
  const auto b = WriteSample(zstd, Options(Compression::kZstd, 64 * 1024), 5000);
  EXPECT_LT(b.stats.bytes * 5, a.stats.bytes * 4);  // the sample is one fifth random bytes
  EXPECT_EQ(ReadBytes(none).size(), a.stats.bytes);
  ::unlink(none.c_str());
  ::unlink(zstd.c_str());
}

TEST(Writer, EmptyFileHasASummary) {
  const std::string path = TempPath("empty.mcap");
  { Writer writer(path); }
  const Reader reader(path);
  ASSERT_NE(reader.statistics(), nullptr);
  EXPECT_EQ(reader.statistics()->message_count, 0u);
  EXPECT_EQ(reader.statistics()->chunk_count, 0u);
  ::unlink(path.c_str());
}

TEST(Writer, SameSchemaAndChannelGiveTheSameId) {
  const std::string path = TempPath("ids.mcap");
  Writer writer(path);
  EXPECT_EQ(writer.AddSchema("a", "omgidl", "x"), 1);
  EXPECT_EQ(writer.AddSchema("b", "omgidl", "y"), 2);
  EXPECT_EQ(writer.AddSchema("a", "omgidl", "x"), 1);
  EXPECT_EQ(writer.AddChannel(1, "t", "cdr"), 1);
  EXPECT_EQ(writer.AddChannel(1, "t", "cdr"), 1);
  EXPECT_EQ(writer.AddChannel(2, "t", "cdr"), 2);
  writer.Close();
  ::unlink(path.c_str());
}

TEST(Writer, BadCallsAreNamed) {
  const std::string path = TempPath("bad.mcap");
  Writer writer(path);
  const std::uint8_t byte = 0;
  EXPECT_NE(ErrorOf([&] { writer.AddChannel(3, "t", "cdr"); }).find("unknown schema id 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { writer.Write(1, 0, 0, 0, &byte, 1); }).find("unknown channel id 1"),
            std::string::npos);
  writer.Close();
  writer.Close();  // idempotent
  EXPECT_NE(ErrorOf([&] { writer.AddSchema("a", "b", "c"); }).find("after Close"),
            std::string::npos);
  WriterOptions zero;
  zero.chunk_size = 0;
  EXPECT_NE(ErrorOf([&] { Writer w(path, zero); }).find("chunk_size"), std::string::npos);
  WriterOptions level;
  level.zstd_level = 40;
  EXPECT_NE(ErrorOf([&] { Writer w(path, level); }).find("zstd_level 40"), std::string::npos);
  ::unlink(path.c_str());
}

TEST(Writer, UnwritablePathIsNamed) {
  const std::string path = "/nonexistent-tentacle-dir/run.mcap";
  EXPECT_EQ(ErrorOf([&] { Writer w(path); }),
            "cannot create " + path + ": No such file or directory");
}

TEST(Writer, FullDiskIsNamed) {
  EXPECT_EQ(ErrorOf([] { Writer w("/dev/full"); }),
            "cannot write /dev/full: No space left on device");
}

// A disk that fills while recording: RLIMIT_FSIZE makes write(2) fail with EFBIG mid-file.
TEST(Writer, WriteFailingMidFileIsNamedAndSticks) {
  const std::string path = TempPath("limit.mcap");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limit = old;
  limit.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  std::string error;
  {
    Writer writer(path, Options(Compression::kNone, 4096));
    const std::uint16_t channel = writer.AddChannel(0, "t", "cdr");
    const std::vector<std::uint8_t> data(200, 7);
    try {
      for (int i = 0; i < 100000; ++i) writer.Write(channel, 0, i, i, data.data(), data.size());
    } catch (const McapError& e) {
      error = e.what();
    }
    EXPECT_EQ(error, "cannot write " + path + ": File too large");
    EXPECT_EQ(ErrorOf([&] { writer.Write(channel, 0, 0, 0, data.data(), data.size()); }), error);
    EXPECT_EQ(ErrorOf([&] { writer.Close(); }), error);
  }  // the destructor swallows it
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  ::unlink(path.c_str());
}

// The summary, walked from the bytes: chunk indexes point at chunk records of their length,
// message index offsets at message index records of their channel, and each entry of those at a
// message record of that channel and log time inside the (uncompressed) chunk.
// The seek: chunks that end before the time are skipped, the first one that reaches it is
// delivered whole (the caller filters).
TEST(Reader, ForEachMessageFromSkipsChunksThatEndBefore) {
  const std::string path = TempPath("seek.mcap");
  {
    Writer writer(path);
    const std::uint16_t schema = writer.AddSchema("m::S", "omgidl", "module m { struct S {}; };");
    const std::uint16_t channel = writer.AddChannel(schema, "t", "cdr", {});
    const std::uint8_t byte = 7;
    for (std::uint32_t i = 0; i < 50; ++i) {
      writer.Write(channel, i, 1000u * i, 1000u * i, &byte, 1);
      if (i % 10 == 9) writer.FlushChunk();
    }
    writer.Close();
  }
  const Reader reader(path);
  std::vector<std::uint64_t> times;
  reader.ForEachMessageFrom(25000, [&](const MessageView& m) {
    times.push_back(m.log_time);
    return true;
  });
  ASSERT_EQ(times.size(), 30u);
  EXPECT_EQ(times.front(), 20000u);
  EXPECT_EQ(times.back(), 49000u);
  std::size_t all = 0;
  reader.ForEachMessageFrom(0, [&](const MessageView&) { return ++all > 0; });
  EXPECT_EQ(all, 50u);
  std::size_t none = 0;
  reader.ForEachMessageFrom(49001, [&](const MessageView&) { return ++none > 0; });
  EXPECT_EQ(none, 0u);
}

TEST(Summary, IndexesPointAtTheirRecords) {
  const std::string path = TempPath("index.mcap");
  const SampleFile sample = WriteSample(path, Options(Compression::kNone, 4096), 2000);
  const std::vector<std::uint8_t> b = ReadBytes(path);
  const auto chunks = ChunkIndexes(b);
  ASSERT_EQ(chunks.size(), sample.stats.chunks);
  std::size_t indexed_messages = 0;
  std::uint64_t previous_end = 0;
  for (const ChunkIndex& c : chunks) {
    ASSERT_EQ(b.at(c.offset), 0x06);
    ASSERT_EQ(U64(b, c.offset + 1) + 9, c.length);
    EXPECT_GE(c.start, previous_end);
    previous_end = c.end;
    const std::size_t compression_size = U32(b, c.offset + 9 + 28);
    const std::size_t records = c.offset + 9 + 32 + compression_size + 8;
    std::uint64_t index_bytes = 0;
    ASSERT_FALSE(c.indexes.empty());
    for (const auto& [channel, at] : c.indexes) {
      ASSERT_EQ(b.at(at), 0x07);
      ASSERT_EQ(U16(b, at + 9), channel);
      index_bytes += 9 + U64(b, at + 1);
      const std::uint32_t entries = U32(b, at + 11);
      for (std::size_t e = 0; e < entries; e += 16) {
        const std::uint64_t log_time = U64(b, at + 15 + e);
        const std::size_t message = records + U64(b, at + 23 + e);
        ASSERT_EQ(b.at(message), 0x05);
        ASSERT_EQ(U16(b, message + 9), channel);
        ASSERT_EQ(U64(b, message + 15), log_time);
        EXPECT_GE(log_time, c.start);
        EXPECT_LE(log_time, c.end);
        ++indexed_messages;
      }
    }
    EXPECT_EQ(index_bytes, c.index_length);
    EXPECT_EQ(c.indexes.begin()->second, c.offset + c.length);  // right after the chunk
  }
  EXPECT_EQ(indexed_messages, sample.messages.size());

  // Footer -> summary -> summary offsets, each group where it says.
  const std::size_t footer = FooterAt(b);
  ASSERT_EQ(b.at(footer), 0x02);
  const std::uint64_t summary_start = U64(b, footer + 9);
  const std::uint64_t offsets_start = U64(b, footer + 17);
  const auto records = Walk(b);
  EXPECT_EQ(b.at(summary_start - 13), 0x0F);  // Data End right before the summary
  std::map<std::uint8_t, int> groups;
  for (const Record& r : records) {
    if (r.op != 0x0E) continue;
    const std::uint8_t op = b.at(r.offset + 9);
    const std::uint64_t start = U64(b, r.offset + 10), length = U64(b, r.offset + 18);
    EXPECT_GE(start, summary_start);
    EXPECT_LE(start + length, offsets_start);
    for (const Record& s : records) {
      if (s.offset >= start && s.offset < start + length) {
        EXPECT_EQ(s.op, op);
      }
    }
    ++groups[op];
  }
  EXPECT_EQ(groups,
            (std::map<std::uint8_t, int>{{0x03, 1}, {0x04, 1}, {0x08, 1}, {0x0B, 1}, {0x0D, 1}}));
  // Two metadata indexes pointing at metadata records.
  for (int i = 0; i < 2; ++i) {
    const Record& index = Find(records, 0x0D, i);
    const std::uint64_t at = U64(b, index.offset + 9);
    EXPECT_EQ(b.at(at), 0x0C);
    EXPECT_EQ(U64(b, at + 1) + 9, U64(b, index.offset + 17));
  }
  ::unlink(path.c_str());
}

TEST(Summary, ReaderRefusesIndexesThatLie) {
  const std::string path = TempPath("lie.mcap");
  WriteSample(path, Options(Compression::kZstd, 4096), 1000);
  const std::vector<std::uint8_t> good = ReadBytes(path);
  const std::size_t footer = FooterAt(good);
  const auto records = Walk(good);
  auto refused = [&](std::vector<std::uint8_t> b, const std::string& what) {
    PutU32(b, footer + 25, 0);  // no summary CRC, so the check behind it is reached
    const std::string error = ErrorOf([&] { Reader r(std::move(b), "lie.mcap"); });
    EXPECT_NE(error.find(what), std::string::npos) << error;
    EXPECT_NE(error.find("lie.mcap: offset "), std::string::npos) << error;
  };
  {
    auto b = good;  // chunk index one byte off
    const Record& index = Find(records, 0x08, 1);
    PutU64(b, index.offset + 9 + 16, U64(b, index.offset + 9 + 16) + 1);
    refused(b, "no Chunk record starts there");
  }
  {
    auto b = good;  // message count
    const Record& stats = Find(records, 0x0B);
    PutU64(b, stats.offset + 9, U64(b, stats.offset + 9) + 1);
    refused(b, "Statistics.message_count is 1001, the file has 1000");
  }
  {
    auto b = good;  // metadata index
    const Record& index = Find(records, 0x0D, 1);
    PutU64(b, index.offset + 9, 8);
    refused(b, "no Metadata record starts there");
  }
  {
    auto b = good;  // summary offset of the channels
    for (const Record& r : records) {
      if (r.op == 0x0E && b.at(r.offset + 9) == 0x04) {
        PutU64(b, r.offset + 18, U64(b, r.offset + 18) - 1);
      }
    }
    refused(b, "Summary Offset of Channel (0x04)");
  }
  ::unlink(path.c_str());
}

TEST(Summary, ReaderRefusesAMessageIndexThatLies) {
  const std::string path = TempPath("lie_index.mcap");
  WriteSample(path, Options(Compression::kNone, 4096), 500);
  std::vector<std::uint8_t> b = ReadBytes(path);
  const auto records = Walk(b);
  const Record& index = Find(records, 0x07, 2);
  PutU64(b, index.offset + 15 + 8, U64(b, index.offset + 15 + 8) + 3);  // first entry's offset
  const Record& data_end = Find(records, 0x0F);
  PutU32(b, data_end.offset + 9, 0);  // no data CRC, so the index check is reached
  const std::string error = ErrorOf([&] { Reader r(std::move(b), "x.mcap"); });
  EXPECT_NE(
      error.find("x.mcap: offset " + std::to_string(index.offset) + ": Message Index of channel"),
      std::string::npos)
      << error;
  EXPECT_NE(error.find("where no Message record starts"), std::string::npos) << error;
  ::unlink(path.c_str());
}

// A file laid out as other writers do (sample_file.h builds it byte by byte; the official reader
// accepts it too, mcap_core_reader_test): definitions inside the chunk, an attachment, messages
// out of time order, and, without a summary, a message outside chunks.
TEST(ForeignLayout, ReadsWithAndWithoutSummary) {
  const Reader with(testing::ForeignFile(true), "with");
  EXPECT_TRUE(with.has_summary());
  EXPECT_EQ(with.profile(), "ros2");
  EXPECT_EQ(with.library(), "another writer 1.0");
  ASSERT_EQ(with.schemas().size(), 1u);
  EXPECT_EQ(with.schemas().at(1).data, "struct Point { long x; };");
  ASSERT_EQ(with.channels().size(), 1u);
  EXPECT_EQ(with.channels().at(7).topic, "/points");
  ASSERT_NE(with.statistics(), nullptr);
  EXPECT_EQ(with.statistics()->attachment_count, 1u);
  EXPECT_EQ(with.metadata().at(0).second.at("user"), "bea");
  std::vector<std::uint64_t> times;
  std::vector<std::size_t> sizes;
  with.ForEachMessage([&](const MessageView& m) {
    times.push_back(m.log_time);
    sizes.push_back(m.size);
    return true;
  });
  EXPECT_EQ(times, (std::vector<std::uint64_t>{100, 300, 200}));
  EXPECT_EQ(sizes, (std::vector<std::size_t>{5, 0, 3}));

  const Reader without(testing::ForeignFile(false), "without");
  EXPECT_FALSE(without.has_summary());
  EXPECT_EQ(without.statistics(), nullptr);
  EXPECT_EQ(without.message_count(), 4u);
}

TEST(ForeignLayout, AttachmentCrcIsChecked) {
  std::vector<std::uint8_t> b = testing::ForeignFile(false);
  const auto records = Walk(b);
  b.at(Find(records, 0x09).offset + 9 + 16 + 4 + 9 + 4 + 10 + 8) ^= 0x20;  // "hello" -> "Hello"
  PutU32(b, Find(records, 0x0F).offset + 9, 0);
  const std::string error = ErrorOf([&] { Reader r(b, "a.mcap"); });
  EXPECT_EQ(error.rfind("a.mcap: offset " + std::to_string(Find(records, 0x09).offset) +
                            ": Attachment CRC mismatch",
                        0),
            0u)
      << error;
}

TEST(ForeignLayout, RecoveredWithoutTheAttachment) {
  const std::string in = TempPath("foreign.mcap"), out = TempPath("foreign_recovered.mcap");
  WriteBytes(in, testing::ForeignFile(false));
  const RecoverResult result = Recover(in, out);
  EXPECT_EQ(result.messages, 4u);
  EXPECT_EQ(result.chunks, 1u);
  EXPECT_EQ(result.metadata, 1u);
  ASSERT_EQ(result.dropped.size(), 1u);
  EXPECT_NE(result.dropped[0].find("Attachment not copied"), std::string::npos);
  const Reader recovered(out);
  EXPECT_EQ(recovered.statistics()->message_count, 4u);
  EXPECT_EQ(recovered.channels().begin()->second.topic, "/points");
  EXPECT_EQ(recovered.schemas().begin()->second.name, "pkg::Point");
  ::unlink(in.c_str());
  ::unlink(out.c_str());
}

class Truncated : public ::testing::TestWithParam<Compression> {};

// Cut inside the last chunk, its message indexes, the data end, the summary or the footer: the
// reader refuses it naming an offset; recovery keeps every chunk that is whole.
TEST_P(Truncated, RefusedWithTheOffsetAndRecoveredWithEveryIntactChunk) {
  const std::string path = TempPath("whole.mcap");
  // In memory where there is a tmpfs: each Recover ends in an fsync.
  const std::string cut_path = testing::ScratchPath("cut.mcap");
  const std::string out_path = testing::ScratchPath("recovered.mcap");
  const SampleFile sample = WriteSample(path, Options(GetParam(), 4096), 600);
  const std::vector<std::uint8_t> whole = ReadBytes(path);
  const auto chunks = ChunkIndexes(whole);
  ASSERT_GE(chunks.size(), 3u);
  const ChunkIndex& last = chunks.back();
  const std::size_t last_chunk_end = last.offset + last.length;
  std::size_t before_last = 0;  // messages in the chunks before the last
  for (const auto& m : sample.messages) before_last += m.log_time < last.start ? 1 : 0;

  const std::uint64_t summary_start = U64(whole, FooterAt(whole) + 9);
  std::size_t cuts = 0;
  for (std::size_t cut = last.offset; cut < whole.size(); ++cut) {
    // Every byte of the chunk's first and last 64 bytes, of its message indexes and Data End, and
    // of the file's last 64 bytes; every 13th byte elsewhere (inside the chunk, the summary).
    const bool every_byte = cut <= last.offset + 64 ||
                            (cut + 64 >= last_chunk_end && cut < summary_start) ||
                            cut + 64 >= whole.size();
    if (!every_byte && (cut - last.offset) % 13 != 0) continue;
    ++cuts;
    std::vector<std::uint8_t> bytes(whole.begin(), whole.begin() + static_cast<long>(cut));
    const std::string error = ErrorOf([&] { Reader r(bytes, "cut.mcap"); });
    ASSERT_EQ(error.rfind("cut.mcap: offset ", 0), 0u) << "cut at " << cut << ": " << error;

    WriteBytes(cut_path, bytes);
    const RecoverResult result = Recover(cut_path, out_path);
    const bool chunk_whole = cut >= last_chunk_end;
    const std::size_t expected = chunk_whole ? sample.messages.size() : before_last;
    ASSERT_EQ(result.messages, expected) << "cut at " << cut;
    ASSERT_EQ(result.chunks, chunk_whole ? chunks.size() : chunks.size() - 1) << cut;
    ASSERT_EQ(result.metadata, 2u) << cut;  // both before the last chunk
    if (!chunk_whole && cut > last.offset) {
      ASSERT_EQ(result.dropped.size(), 1u) << cut;
      EXPECT_NE(result.dropped[0].find("offset " + std::to_string(last.offset)), std::string::npos)
          << result.dropped[0];
      EXPECT_EQ(result.dropped_bytes, cut - last.offset);
    }
    const Reader recovered(out_path);
    const auto messages = ReadAll(recovered);
    ASSERT_EQ(messages.size(), expected);
    ExpectSameMessages(messages, std::vector<testing::SampleMessage>(
                                     sample.messages.begin(),
                                     sample.messages.begin() + static_cast<long>(expected)));
    const Statistics* stats = recovered.statistics();
    ASSERT_NE(stats, nullptr);
    std::uint64_t counted = 0;
    for (const auto& [channel, n] : stats->channel_message_counts) counted += n;
    ASSERT_EQ(counted, expected);
    ASSERT_EQ(recovered.channels().size(), 4u);
  }
  EXPECT_GT(cuts, 200u);
  ::unlink(path.c_str());
  ::unlink(cut_path.c_str());
  ::unlink(out_path.c_str());
}

INSTANTIATE_TEST_SUITE_P(NoneAndZstd, Truncated,
                         ::testing::Values(Compression::kNone, Compression::kZstd));

// What a killed recorder leaves: everything up to the last FlushChunk, no summary.
TEST(Recover, AKilledWriterLeavesEveryFlushedChunk) {
  const std::string path = TempPath("killed.mcap");
  const std::string copy = TempPath("killed_copy.mcap");
  const std::string out = TempPath("killed_recovered.mcap");
  {
    Writer writer(path);  // zstd, 1 MiB chunks: nothing reaches the file without a flush
    const std::uint16_t schema = writer.AddSchema("s", "omgidl", "struct S { long x; };");
    const std::uint16_t channel = writer.AddChannel(schema, "t", "cdr");
    writer.AddMetadata("session", {{"scenario", "grasp"}});
    const std::uint8_t data[100] = {1, 2, 3};
    for (std::uint32_t i = 0; i < 500; ++i) {
      writer.Write(channel, i, 1000 + i, 1000 + i, data, sizeof(data));
      if (i == 199 || i == 399) writer.FlushChunk();
    }
    WriteBytes(copy, ReadBytes(path));  // the file as a SIGKILL now would leave it
    EXPECT_EQ(writer.stats().chunks, 2u);
  }
  EXPECT_NE(ErrorOf([&] { Reader r(copy); }).find("the file ends without a Footer"),
            std::string::npos);
  const RecoverResult result = Recover(copy, out);
  EXPECT_EQ(result.messages, 400u);
  EXPECT_EQ(result.chunks, 2u);
  EXPECT_EQ(result.dropped_bytes, 0u);
  EXPECT_TRUE(result.dropped.empty());
  const Reader recovered(out);
  const Statistics* stats = recovered.statistics();
  ASSERT_NE(stats, nullptr);
  EXPECT_EQ(stats->channel_message_counts.at(1), 400u);
  EXPECT_EQ(recovered.metadata().at(0).second.at("scenario"), "grasp");
  EXPECT_EQ(recovered.schemas().at(1).data, "struct S { long x; };");
  // And the whole file reads complete.
  EXPECT_EQ(Reader(path).statistics()->message_count, 500u);
  ::unlink(path.c_str());
  ::unlink(copy.c_str());
  ::unlink(out.c_str());
}

TEST(Recover, RefusesToOverwriteItsInput) {
  const std::string path = TempPath("self.mcap");
  WriteSample(path, {}, 10);
  EXPECT_NE(ErrorOf([&] { Recover(path, path); }).find("into itself"), std::string::npos);
  EXPECT_EQ(Reader(path).message_count(), 10u);
  ::unlink(path.c_str());
}

TEST(Corruption, DataSectionCrcIsCheckedFirst) {
  const std::string path = TempPath("crc.mcap");
  WriteSample(path, Options(Compression::kZstd, 4096), 500);
  std::vector<std::uint8_t> b = ReadBytes(path);
  const auto records = Walk(b);
  const Record& chunk = Find(records, 0x06, 1);
  b.at(chunk.offset + 100) ^= 0x10;
  const Record& data_end = Find(records, 0x0F);
  const std::string error = ErrorOf([&] { Reader r(b, "crc.mcap"); });
  EXPECT_EQ(
      error.rfind(
          "crc.mcap: offset " + std::to_string(data_end.offset) + ": data section CRC mismatch", 0),
      0u)
      << error;
  ::unlink(path.c_str());
}

TEST(Corruption, ChunkCrcNamesTheChunk) {
  const std::string path = TempPath("chunk_crc.mcap");
  const std::string out = TempPath("chunk_crc_recovered.mcap");
  const SampleFile sample = WriteSample(path, Options(Compression::kNone, 4096), 500);
  std::vector<std::uint8_t> b = ReadBytes(path);
  const auto records = Walk(b);
  const Record& chunk = Find(records, 0x06, 2);
  b.at(chunk.offset + chunk.length - 5) ^= 0x01;  // inside a message's data
  PutU32(b, Find(records, 0x0F).offset + 9, 0);   // no data section CRC to catch it first
  const std::string error = ErrorOf([&] { Reader r(b, "chunk.mcap"); });
  EXPECT_EQ(
      error.rfind("chunk.mcap: offset " + std::to_string(chunk.offset) + ": chunk CRC mismatch", 0),
      0u)
      << error;
  // Recovery drops that chunk alone.
  WriteBytes(path, b);
  const RecoverResult result = Recover(path, out);
  ASSERT_EQ(result.dropped.size(), 1u);
  EXPECT_NE(
      result.dropped[0].find("offset " + std::to_string(chunk.offset) + ": chunk CRC mismatch"),
      std::string::npos);
  EXPECT_EQ(result.dropped_bytes, chunk.length + 9);
  EXPECT_EQ(result.chunks, sample.stats.chunks - 1);
  EXPECT_LT(result.messages, sample.messages.size());
  EXPECT_GT(result.messages, sample.messages.size() / 2);
  EXPECT_EQ(Reader(out).message_count(), result.messages);
  ::unlink(path.c_str());
  ::unlink(out.c_str());
}

TEST(Corruption, SummaryCrcIsChecked) {
  const std::string path = TempPath("summary_crc.mcap");
  WriteSample(path, {}, 100);
  std::vector<std::uint8_t> b = ReadBytes(path);
  const std::size_t footer = FooterAt(b);
  b.at(U64(b, footer + 9) + 12) ^= 0x01;  // inside the first summary record
  const std::string error = ErrorOf([&] { Reader r(b, "s.mcap"); });
  EXPECT_NE(error.find("s.mcap: offset " + std::to_string(footer) + ": summary CRC mismatch"),
            std::string::npos)
      << error;
  ::unlink(path.c_str());
}

TEST(Corruption, ForeignFilesAreNotMcap) {
  const std::string path = TempPath("foreign.zip");
  WriteBytes(path, {'P', 'K', 3, 4, 20, 0, 0, 0, 8, 0, 1, 2, 3});
  EXPECT_EQ(ErrorOf([&] { Reader r(path); }), path + ": not an MCAP file: bad magic at offset 0");
  EXPECT_EQ(ErrorOf([&] { Recover(path, path + ".out"); }),
            path + ": not an MCAP file: bad magic at offset 0");
  WriteBytes(path, {});
  EXPECT_EQ(ErrorOf([&] { Reader r(path); }),
            path + ": not an MCAP file: bad magic at offset 0 (the file has 0 bytes)");
  EXPECT_EQ(ErrorOf([] { Reader r("/nonexistent-tentacle.mcap"); }),
            "cannot open /nonexistent-tentacle.mcap: No such file or directory");
  ::unlink(path.c_str());
}

TEST(Corruption, MagicOnlyAndCutHeader) {
  std::vector<std::uint8_t> b = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  EXPECT_EQ(ErrorOf([&] { Reader r(b, "m"); }),
            "m: offset 8: the file ends without a Footer (cut short?)");
  b.push_back(0x01);
  EXPECT_NE(ErrorOf([&] { Reader r(b, "m"); }).find("m: offset 8: record cut short"),
            std::string::npos);
}

}  // namespace
}  // namespace tentacle::mcap
