// The MCAP reader (reader.h). The constructor walks the whole file once, front to back: every
// record framed, every chunk decompressed and its CRC checked, every index compared with the
// records it points at, so that a file it accepts reads without surprise later (ForEachMessage
// decompresses again rather than holding every chunk in memory).
#include "tentacle/mcap/reader.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <set>

#include "format.h"

namespace tentacle::mcap {

using internal::ChunkHeader;
using internal::Fields;
using internal::OpName;
using internal::ParseMessage;
using internal::Place;
using internal::RecordFrame;

namespace {

constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();

std::string Hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof(text), "%08X", v);
  return text;
}

}  // namespace

class Reader::Validator {
 public:
  explicit Validator(Reader& reader) : r_(reader) { place_.name = &reader.name_; }
  void Run();

 private:
  struct ChunkInfo {
    std::uint64_t length = 0;
    ChunkHeader header;
    std::map<std::uint16_t, std::uint64_t> indexes;  // channel -> offset of its Message Index
    std::uint64_t index_length = 0;
    bool indexed = false;  // a Chunk Index points at it
  };
  struct MetadataInfo {
    std::uint64_t length = 0;
    std::string name;
    bool indexed = false;
  };
  struct AttachmentInfo {
    std::uint64_t length = 0, log_time = 0, create_time = 0, data_size = 0;
    std::string name, media_type;
    bool indexed = false;
  };
  struct ChunkMessage {
    std::uint64_t offset = 0, log_time = 0;
    std::uint16_t channel = 0;
    bool indexed = false;
  };

  void Expect(bool ok, std::uint64_t offset, const std::string& what) const {
    if (!ok) place_.Fail(offset, what);
  }
  void CheckCrcsFirst();
  void OnHeader(Fields& f);
  void OnSchema(Fields& f, std::uint64_t offset, const Place& place, bool in_summary);
  void OnChannel(Fields& f, std::uint64_t offset, const Place& place, bool in_summary);
  MessageView OnMessage(Fields& f, std::uint64_t offset, const Place& place);
  void OnChunk(Fields& f, std::uint64_t offset, const RecordFrame& record);
  void OnMessageIndex(Fields& f, std::uint64_t offset, const RecordFrame& record);
  void FinishMessageIndexes();
  void OnAttachment(Fields& f, std::uint64_t offset, const RecordFrame& record);
  void OnMetadata(Fields& f, std::uint64_t offset, const RecordFrame& record);
  void OnDataEnd(Fields& f, std::uint64_t offset);
  void OnChunkIndex(Fields& f, std::uint64_t offset);
  void OnAttachmentIndex(Fields& f, std::uint64_t offset);
  void OnMetadataIndex(Fields& f, std::uint64_t offset);
  void OnStatistics(Fields& f, std::uint64_t offset);
  void OnFooter(Fields& f, std::uint64_t offset, const RecordFrame& record);

  Reader& r_;
  Place place_;
  internal::ChunkDecoder decoder_;

  std::map<std::uint64_t, ChunkInfo> chunks_;
  std::map<std::uint64_t, MetadataInfo> metadata_;
  std::map<std::uint64_t, AttachmentInfo> attachments_;
  std::vector<ChunkMessage> chunk_messages_;  // of the chunk the next Message Indexes belong to
  std::uint64_t last_chunk_ = kNone;
  std::map<std::uint16_t, std::uint64_t> counts_;  // messages per channel
  std::uint64_t start_time_ = 0, end_time_ = 0;

  std::uint64_t data_crc_checked_at_ = kNone;  // the Data End whose CRC CheckCrcsFirst checked
  std::uint64_t summary_first_ = 0, offsets_first_ = 0;
  std::set<std::uint16_t> summary_schemas_, summary_channels_;
  struct Group {
    std::uint64_t start = 0, length = 0;
  };
  std::map<std::uint8_t, Group> groups_;  // summary records by opcode
  std::uint8_t current_group_ = 0;
  struct SummaryOffset {
    std::uint64_t at = 0;
    std::uint8_t op = 0;
    Group group;
  };
  std::vector<SummaryOffset> summary_offsets_;
  std::uint64_t chunk_index_count_ = 0, metadata_index_count_ = 0, attachment_index_count_ = 0;
};

void Reader::Validator::Run() {
  const std::uint8_t* data = r_.data_;
  const std::size_t size = r_.size_;
  internal::CheckLeadingMagic(data, size, r_.name_);
  CheckCrcsFirst();
  std::uint64_t pos = sizeof(internal::kMagic);
  enum class Section { kData, kSummary, kSummaryOffsets } section = Section::kData;
  bool header = false;
  for (;;) {
    Expect(pos != size, pos, "the file ends without a Footer (cut short?)");
    const RecordFrame rec = internal::FrameAt(data, size, pos, place_, "file");
    Fields f(rec.content, rec.length, rec.op, pos, place_);
    if (!header) {
      Expect(rec.op == internal::kHeader, pos,
             "expected a Header record after the magic, found " + OpName(rec.op));
      OnHeader(f);
      header = true;
      pos += rec.total();
      continue;
    }
    if (rec.op != internal::kMessageIndex) FinishMessageIndexes();
    if (rec.op == internal::kFooter) {
      OnFooter(f, pos, rec);
      return;
    }
    if (section == Section::kData) {
      switch (rec.op) {
        case internal::kHeader:
          place_.Fail(pos, "a second Header record");
        case internal::kSchema:
          OnSchema(f, pos, place_, false);
          break;
        case internal::kChannel:
          OnChannel(f, pos, place_, false);
          break;
        case internal::kMessage:
          r_.items_.push_back({false, pos, OnMessage(f, pos, place_).log_time});
          break;
        case internal::kChunk:
          OnChunk(f, pos, rec);
          break;
        case internal::kMessageIndex:
          OnMessageIndex(f, pos, rec);
          break;
        case internal::kAttachment:
          OnAttachment(f, pos, rec);
          break;
        case internal::kMetadata:
          OnMetadata(f, pos, rec);
          break;
        case internal::kDataEnd:
          OnDataEnd(f, pos);
          section = Section::kSummary;
          break;
        case internal::kChunkIndex:
        case internal::kAttachmentIndex:
        case internal::kStatistics:
        case internal::kMetadataIndex:
        case internal::kSummaryOffset:
          place_.Fail(pos, OpName(rec.op) + " record in the data section (before Data End)");
        default:
          break;  // private or future records: skipped, as the spec asks
      }
    } else if (rec.op == internal::kSummaryOffset) {
      if (section == Section::kSummary) offsets_first_ = pos;
      section = Section::kSummaryOffsets;
      SummaryOffset o;
      o.at = pos;
      o.op = f.U8("group_opcode");
      o.group.start = f.U64("group_start");
      o.group.length = f.U64("group_length");
      summary_offsets_.push_back(o);
    } else {
      Expect(section == Section::kSummary, pos,
             OpName(rec.op) + " record after the Summary Offset records");
      if (summary_first_ == 0) summary_first_ = pos;
      if (rec.op != current_group_) {
        Expect(groups_.count(rec.op) == 0, pos,
               "summary records not grouped by opcode: a second group of " + OpName(rec.op));
        groups_[rec.op].start = pos;
        current_group_ = rec.op;
      }
      groups_[rec.op].length += rec.total();
      switch (rec.op) {
        case internal::kSchema:
          OnSchema(f, pos, place_, true);
          break;
        case internal::kChannel:
          OnChannel(f, pos, place_, true);
          break;
        case internal::kChunkIndex:
          OnChunkIndex(f, pos);
          break;
        case internal::kAttachmentIndex:
          OnAttachmentIndex(f, pos);
          break;
        case internal::kMetadataIndex:
          OnMetadataIndex(f, pos);
          break;
        case internal::kStatistics:
          OnStatistics(f, pos);
          break;
        case internal::kHeader:
        case internal::kMessage:
        case internal::kChunk:
        case internal::kMessageIndex:
        case internal::kAttachment:
        case internal::kMetadata:
        case internal::kDataEnd:
          place_.Fail(pos, OpName(rec.op) + " record in the summary section (after Data End)");
        default:
          break;
      }
    }
    pos += rec.total();
  }
}

// A complete file's CRCs are checked before its records are parsed, so that damage is reported as
// what it is (a CRC mismatch) rather than as whatever a flipped bit makes of the record it hit.
void Reader::Validator::CheckCrcsFirst() {
  const std::uint8_t* d = r_.data_;
  const std::size_t size = r_.size_;
  constexpr std::size_t kTail = internal::kRecordPrefix + 20 + sizeof(internal::kMagic);
  if (size < sizeof(internal::kMagic) + kTail ||
      std::memcmp(d + size - sizeof(internal::kMagic), internal::kMagic,
                  sizeof(internal::kMagic)) != 0) {
    return;
  }
  const std::uint64_t footer = size - kTail;
  if (d[footer] != internal::kFooter || internal::LoadU64(d + footer + 1) != 20) return;
  const std::uint64_t summary_start = internal::LoadU64(d + footer + 9);
  const std::uint64_t offsets_start = internal::LoadU64(d + footer + 17);
  const std::uint64_t data_end = summary_start - 13;
  if (summary_start >= sizeof(internal::kMagic) + 13 && summary_start <= footer &&
      d[data_end] == internal::kDataEnd && internal::LoadU64(d + data_end + 1) == 4) {
    const std::uint32_t crc = internal::LoadU32(d + data_end + 9);
    if (crc != 0) {
      const std::uint32_t computed = internal::Crc32(0, d, static_cast<std::size_t>(data_end));
      Expect(crc == computed, data_end,
             "data section CRC mismatch: Data End says " + Hex32(crc) + ", bytes 0.." +
                 std::to_string(data_end) + " give " + Hex32(computed));
      data_crc_checked_at_ = data_end;
    }
  }
  const std::uint32_t crc = internal::LoadU32(d + footer + 25);
  const std::uint64_t from =
      summary_start != 0 ? summary_start : (offsets_start != 0 ? offsets_start : footer);
  if (crc != 0 && from >= sizeof(internal::kMagic) && from <= footer) {
    const std::uint32_t computed =
        internal::Crc32(0, d + from, static_cast<std::size_t>(footer + 25 - from));
    Expect(crc == computed, footer,
           "summary CRC mismatch: the Footer says " + Hex32(crc) + ", bytes " +
               std::to_string(from) + ".." + std::to_string(footer + 25) + " give " +
               Hex32(computed));
  }
}

void Reader::Validator::OnHeader(Fields& f) {
  r_.profile_ = f.String("profile");
  r_.library_ = f.String("library");
}

void Reader::Validator::OnSchema(Fields& f, std::uint64_t offset, const Place& place,
                                 bool in_summary) {
  const SchemaRecord s = internal::ParseSchema(f);
  if (s.id == 0) return;  // invalid, and to be ignored (the spec)
  const auto [it, inserted] = r_.schemas_.emplace(s.id, s);
  if (!inserted && !(it->second == s)) {
    place.Fail(offset, "Schema " + std::to_string(s.id) +
                           " differs from the Schema record of that id before it");
  }
  if (in_summary) summary_schemas_.insert(s.id);
}

void Reader::Validator::OnChannel(Fields& f, std::uint64_t offset, const Place& place,
                                  bool in_summary) {
  const ChannelRecord c = internal::ParseChannel(f);
  if (c.schema_id != 0 && r_.schemas_.count(c.schema_id) == 0) {
    place.Fail(offset, "Channel " + std::to_string(c.id) + " (" + c.topic + ") refers to schema " +
                           std::to_string(c.schema_id) + ", which no Schema record before it has");
  }
  const auto [it, inserted] = r_.channels_.emplace(c.id, c);
  if (!inserted && !(it->second == c)) {
    place.Fail(offset, "Channel " + std::to_string(c.id) +
                           " differs from the Channel record of that id before it");
  }
  if (in_summary) summary_channels_.insert(c.id);
}

MessageView Reader::Validator::OnMessage(Fields& f, std::uint64_t offset, const Place& place) {
  const MessageView m = ParseMessage(f);
  if (r_.channels_.count(m.channel_id) == 0) {
    place.Fail(offset, "Message on channel " + std::to_string(m.channel_id) +
                           ", which no Channel record before it has");
  }
  if (r_.message_count_ == 0) {
    start_time_ = end_time_ = m.log_time;
  } else {
    start_time_ = std::min(start_time_, m.log_time);
    end_time_ = std::max(end_time_, m.log_time);
  }
  ++r_.message_count_;
  ++counts_[m.channel_id];
  return m;
}

void Reader::Validator::OnChunk(Fields& f, std::uint64_t offset, const RecordFrame& record) {
  ChunkInfo info;
  info.length = record.total();
  info.header = internal::ParseChunk(f);
  const ChunkHeader& c = info.header;
  const std::uint8_t* records = decoder_.Records(c, offset, place_);
  Place inner = place_;
  inner.in_chunk = true;
  inner.chunk_offset = offset;
  chunk_messages_.clear();
  std::uint64_t first = 0, last = 0;
  const auto n = static_cast<std::size_t>(c.uncompressed_size);
  for (std::uint64_t at = 0; at < n;) {
    const RecordFrame r = internal::FrameAt(records, n, at, inner, "chunk's records");
    Fields g(r.content, r.length, r.op, at, inner);
    switch (r.op) {
      case internal::kSchema:
        OnSchema(g, at, inner, false);
        break;
      case internal::kChannel:
        OnChannel(g, at, inner, false);
        break;
      case internal::kMessage: {
        const MessageView m = OnMessage(g, at, inner);
        first = chunk_messages_.empty() ? m.log_time : std::min(first, m.log_time);
        last = chunk_messages_.empty() ? m.log_time : std::max(last, m.log_time);
        chunk_messages_.push_back({at, m.log_time, m.channel_id, false});
        break;
      }
      case internal::kHeader:
      case internal::kFooter:
      case internal::kChunk:
      case internal::kMessageIndex:
      case internal::kChunkIndex:
      case internal::kAttachment:
      case internal::kAttachmentIndex:
      case internal::kStatistics:
      case internal::kMetadata:
      case internal::kMetadataIndex:
      case internal::kSummaryOffset:
      case internal::kDataEnd:
        inner.Fail(at, OpName(r.op) + " record inside a chunk");
      default:
        break;
    }
    at += r.total();
  }
  Expect(c.message_start_time == first && c.message_end_time == last, offset,
         "Chunk says its messages span " + std::to_string(c.message_start_time) + ".." +
             std::to_string(c.message_end_time) + " ns, they span " + std::to_string(first) + ".." +
             std::to_string(last));
  r_.items_.push_back({true, offset, c.message_end_time});
  chunks_.emplace(offset, std::move(info));
  last_chunk_ = offset;
}

void Reader::Validator::OnMessageIndex(Fields& f, std::uint64_t offset, const RecordFrame& record) {
  Expect(last_chunk_ != kNone, offset, "Message Index record not right after a Chunk");
  ChunkInfo& chunk = chunks_.at(last_chunk_);
  const std::uint16_t channel = f.U16("channel_id");
  const std::uint32_t bytes = f.U32("records");
  Expect(bytes % 16 == 0, offset,
         "Message Index records field of " + std::to_string(bytes) + " bytes, not 16 per entry");
  const std::uint8_t* entries = f.Bytes(bytes, "records");
  Expect(chunk.indexes.emplace(channel, offset).second, offset,
         "a second Message Index of channel " + std::to_string(channel) + " for the chunk at " +
             std::to_string(last_chunk_));
  chunk.index_length += record.total();
  for (std::uint32_t i = 0; i < bytes; i += 16) {
    const std::uint64_t log_time = internal::LoadU64(entries + i);
    const std::uint64_t at = internal::LoadU64(entries + i + 8);
    const auto it = std::lower_bound(
        chunk_messages_.begin(), chunk_messages_.end(), at,
        [](const ChunkMessage& m, std::uint64_t value) { return m.offset < value; });
    const char* wrong = nullptr;  // the messages are built only for a file that is wrong
    if (it == chunk_messages_.end() || it->offset != at) {
      wrong = ", where no Message record starts";
    } else if (it->channel != channel) {
      wrong = ", a message of another channel";
    } else if (it->log_time != log_time) {
      wrong = ", a message of another log time";
    } else if (it->indexed) {
      wrong = ", which an entry before it indexes already";
    }
    if (wrong != nullptr) {
      place_.Fail(offset, "Message Index of channel " + std::to_string(channel) + ": entry " +
                              std::to_string(i / 16) + " points at offset " + std::to_string(at) +
                              " of the chunk at " + std::to_string(last_chunk_) + wrong);
    }
    it->indexed = true;
  }
}

void Reader::Validator::FinishMessageIndexes() {
  if (last_chunk_ == kNone) return;
  const ChunkInfo& chunk = chunks_.at(last_chunk_);
  if (!chunk.indexes.empty()) {
    for (const ChunkMessage& m : chunk_messages_) {
      if (!m.indexed) {
        place_.Fail(last_chunk_, "the chunk's message at offset " + std::to_string(m.offset) +
                                     " (channel " + std::to_string(m.channel) +
                                     ") is in none of its Message Index records");
      }
    }
  }
  last_chunk_ = kNone;
}

void Reader::Validator::OnAttachment(Fields& f, std::uint64_t offset, const RecordFrame& record) {
  AttachmentInfo a;
  a.length = record.total();
  a.log_time = f.U64("log_time");
  a.create_time = f.U64("create_time");
  a.name = f.String("name");
  a.media_type = f.String("media_type");
  a.data_size = f.U64("data");
  f.Bytes(a.data_size, "data");
  const std::uint64_t covered = record.length - f.remaining();
  const std::uint32_t crc = f.U32("crc");
  if (crc != 0) {
    const std::uint32_t computed =
        internal::Crc32(0, record.content, static_cast<std::size_t>(covered));
    Expect(
        crc == computed, offset,
        "Attachment CRC mismatch: the record says " + Hex32(crc) + ", its data " + Hex32(computed));
  }
  attachments_.emplace(offset, std::move(a));
}

void Reader::Validator::OnMetadata(Fields& f, std::uint64_t offset, const RecordFrame& record) {
  std::string name = f.String("name");
  auto values = f.StringMap("metadata");
  metadata_.emplace(offset, MetadataInfo{record.total(), name, false});
  r_.metadata_.emplace_back(std::move(name), std::move(values));
}

void Reader::Validator::OnDataEnd(Fields& f, std::uint64_t offset) {
  const std::uint32_t crc = f.U32("data_section_crc");
  if (crc == 0 || offset == data_crc_checked_at_) return;
  const std::uint32_t computed = internal::Crc32(0, r_.data_, static_cast<std::size_t>(offset));
  Expect(crc == computed, offset,
         "data section CRC mismatch: Data End says " + Hex32(crc) + ", bytes 0.." +
             std::to_string(offset) + " give " + Hex32(computed));
}

void Reader::Validator::OnChunkIndex(Fields& f, std::uint64_t offset) {
  ++chunk_index_count_;
  const std::uint64_t start = f.U64("message_start_time");
  const std::uint64_t end = f.U64("message_end_time");
  const std::uint64_t at = f.U64("chunk_start_offset");
  const std::uint64_t length = f.U64("chunk_length");
  const auto indexes = f.U16U64Map("message_index_offsets");
  const std::uint64_t index_length = f.U64("message_index_length");
  const std::string compression = f.String("compression");
  const std::uint64_t compressed = f.U64("compressed_size");
  const std::uint64_t uncompressed = f.U64("uncompressed_size");
  const auto it = chunks_.find(at);
  const std::string what = "Chunk Index of the chunk at " + std::to_string(at) + ": ";
  Expect(it != chunks_.end(), offset, what + "no Chunk record starts there");
  ChunkInfo& c = it->second;
  Expect(!c.indexed, offset, what + "a second Chunk Index of it");
  c.indexed = true;
  Expect(length == c.length, offset,
         what + "chunk_length " + std::to_string(length) + ", the record has " +
             std::to_string(c.length));
  Expect(start == c.header.message_start_time && end == c.header.message_end_time, offset,
         what + "message times differ from the chunk's");
  Expect(compression == c.header.compression && compressed == c.header.records_size &&
             uncompressed == c.header.uncompressed_size,
         offset, what + "compression or sizes differ from the chunk's");
  if (!indexes.empty()) {  // an empty map: no message indexing (the spec)
    Expect(indexes == c.indexes, offset,
           what + "message_index_offsets do not point at the Message Index records after it");
    Expect(index_length == c.index_length, offset,
           what + "message_index_length " + std::to_string(index_length) + ", the records take " +
               std::to_string(c.index_length));
  }
}

void Reader::Validator::OnAttachmentIndex(Fields& f, std::uint64_t offset) {
  ++attachment_index_count_;
  const std::uint64_t at = f.U64("offset");
  AttachmentInfo a;
  a.length = f.U64("length");
  a.log_time = f.U64("log_time");
  a.create_time = f.U64("create_time");
  a.data_size = f.U64("data_size");
  a.name = f.String("name");
  a.media_type = f.String("media_type");
  const auto it = attachments_.find(at);
  const std::string what = "Attachment Index of offset " + std::to_string(at) + ": ";
  Expect(it != attachments_.end(), offset, what + "no Attachment record starts there");
  AttachmentInfo& b = it->second;
  Expect(a.length == b.length && a.log_time == b.log_time && a.create_time == b.create_time &&
             a.data_size == b.data_size && a.name == b.name && a.media_type == b.media_type,
         offset, what + "fields differ from the attachment's");
  Expect(!b.indexed, offset, what + "a second index of it");
  b.indexed = true;
}

void Reader::Validator::OnMetadataIndex(Fields& f, std::uint64_t offset) {
  ++metadata_index_count_;
  const std::uint64_t at = f.U64("offset");
  const std::uint64_t length = f.U64("length");
  const std::string name = f.String("name");
  const auto it = metadata_.find(at);
  const std::string what = "Metadata Index of offset " + std::to_string(at) + ": ";
  Expect(it != metadata_.end(), offset, what + "no Metadata record starts there");
  Expect(length == it->second.length && name == it->second.name, offset,
         what + "length or name differ from the record's");
  Expect(!it->second.indexed, offset, what + "a second index of it");
  it->second.indexed = true;
}

void Reader::Validator::OnStatistics(Fields& f, std::uint64_t offset) {
  Expect(!r_.statistics_, offset, "a second Statistics record");
  Statistics s;
  s.message_count = f.U64("message_count");
  s.schema_count = f.U16("schema_count");
  s.channel_count = f.U32("channel_count");
  s.attachment_count = f.U32("attachment_count");
  s.metadata_count = f.U32("metadata_count");
  s.chunk_count = f.U32("chunk_count");
  s.message_start_time = f.U64("message_start_time");
  s.message_end_time = f.U64("message_end_time");
  s.channel_message_counts = f.U16U64Map("channel_message_counts");
  auto count = [&](const char* field, std::uint64_t said, std::uint64_t found) {
    Expect(said == found, offset,
           std::string("Statistics.") + field + " is " + std::to_string(said) + ", the file has " +
               std::to_string(found));
  };
  count("message_count", s.message_count, r_.message_count_);
  count("schema_count", s.schema_count, r_.schemas_.size());
  count("channel_count", s.channel_count, r_.channels_.size());
  count("attachment_count", s.attachment_count, attachments_.size());
  count("metadata_count", s.metadata_count, metadata_.size());
  count("chunk_count", s.chunk_count, chunks_.size());
  count("message_start_time", s.message_start_time, start_time_);
  count("message_end_time", s.message_end_time, end_time_);
  if (!s.channel_message_counts.empty()) {  // empty: not available (the spec)
    for (const auto& [channel, n] : s.channel_message_counts) {
      Expect(summary_channels_.count(channel) == 1, offset,
             "Statistics counts channel " + std::to_string(channel) +
                 ", which has no Channel record in the summary before it");
      const auto it = counts_.find(channel);
      count(("channel_message_counts[" + std::to_string(channel) + "]").c_str(), n,
            it == counts_.end() ? 0 : it->second);
    }
    for (const auto& [channel, n] : counts_) {
      Expect(s.channel_message_counts.count(channel) == 1, offset,
             "Statistics.channel_message_counts lacks channel " + std::to_string(channel) +
                 ", which has " + std::to_string(n) + " messages");
    }
  }
  r_.statistics_ = std::move(s);
}

void Reader::Validator::OnFooter(Fields& f, std::uint64_t offset, const RecordFrame& record) {
  const std::uint64_t summary_start = f.U64("summary_start");
  const std::uint64_t summary_offset_start = f.U64("summary_offset_start");
  f.U32("summary_crc");
  const std::uint64_t end = offset + record.total();
  const std::size_t size = r_.size_;
  Expect(size - end >= sizeof(internal::kMagic), end,
         "the file ends " + std::to_string(size - end) +
             " bytes after the Footer, inside the closing magic (cut short?)");
  Expect(std::memcmp(r_.data_ + end, internal::kMagic, sizeof(internal::kMagic)) == 0, end,
         "bad closing magic after the Footer");
  Expect(size - end == sizeof(internal::kMagic), end + sizeof(internal::kMagic),
         std::to_string(size - end - sizeof(internal::kMagic)) + " bytes after the closing magic");
  Expect(summary_start == summary_first_, offset,
         "Footer.summary_start is " + std::to_string(summary_start) + ", the summary starts at " +
             std::to_string(summary_first_) + (summary_first_ == 0 ? " (there is none)" : ""));
  Expect(summary_offset_start == offsets_first_, offset,
         "Footer.summary_offset_start is " + std::to_string(summary_offset_start) +
             ", the Summary Offset records start at " + std::to_string(offsets_first_) +
             (offsets_first_ == 0 ? " (there are none)" : ""));
  // The summary CRC was checked by CheckCrcsFirst: a Footer followed by the magic is where it
  // looks, and a summary_start it could not use fails the check above.
  for (const SummaryOffset& o : summary_offsets_) {
    const auto it = groups_.find(o.op);
    Expect(it != groups_.end() && it->second.start == o.group.start &&
               it->second.length == o.group.length,
           o.at,
           "Summary Offset of " + OpName(o.op) + " says " + std::to_string(o.group.length) +
               " bytes at " + std::to_string(o.group.start) + ", the summary has " +
               (it == groups_.end() ? std::string("no such group")
                                    : std::to_string(it->second.length) + " bytes at " +
                                          std::to_string(it->second.start)));
  }
  if (chunk_index_count_ > 0) {
    for (const auto& [at, chunk] : chunks_) {
      Expect(chunk.indexed, at, "Chunk without a Chunk Index, though the summary indexes chunks");
    }
    // Indexed readers find channels and schemas in the summary only (the spec's MUST).
    for (const auto& [channel, n] : counts_) {
      Expect(summary_channels_.count(channel) == 1, offset,
             "channel " + std::to_string(channel) +
                 " has messages but no Channel record in the "
                 "summary, though the summary indexes chunks");
      const std::uint16_t schema = r_.channels_.at(channel).schema_id;
      Expect(schema == 0 || summary_schemas_.count(schema) == 1, offset,
             "schema " + std::to_string(schema) + " of channel " + std::to_string(channel) +
                 " has no Schema record in the summary, though the summary indexes chunks");
    }
  }
  if (metadata_index_count_ > 0) {
    for (const auto& [at, m] : metadata_) {
      Expect(m.indexed, at, "Metadata record without a Metadata Index, though others have one");
    }
  }
  if (attachment_index_count_ > 0) {
    for (const auto& [at, a] : attachments_) {
      Expect(a.indexed, at, "Attachment without an Attachment Index, though others have one");
    }
  }
  r_.has_summary_ = summary_first_ != 0;
}

Reader::Reader(const std::string& path) : name_(path) {
  internal::FileBytes file(path);
  size_ = file.size();
  mapping_ = file.Release(owned_);
  data_ = mapping_ != nullptr ? static_cast<const std::uint8_t*>(mapping_) : owned_.data();
  try {
    Validate();
  } catch (...) {
    if (mapping_ != nullptr) ::munmap(mapping_, size_);
    throw;
  }
}

Reader::Reader(std::vector<std::uint8_t> bytes, std::string name)
    : name_(std::move(name)), owned_(std::move(bytes)) {
  data_ = owned_.data();
  size_ = owned_.size();
  Validate();
}

Reader::~Reader() {
  if (mapping_ != nullptr) ::munmap(mapping_, size_);
}

void Reader::Validate() { Validator(*this).Run(); }

void Reader::ForEachMessage(const std::function<bool(const MessageView&)>& on_message) const {
  ForEachMessageFrom(0, on_message);
}

void Reader::ForEachMessageFrom(std::uint64_t log_time,
                                const std::function<bool(const MessageView&)>& on_message) const {
  internal::ChunkDecoder decoder;
  Place place;
  place.name = &name_;
  for (const Item& item : items_) {
    if (item.end_time < log_time) continue;
    const RecordFrame rec = internal::FrameAt(data_, size_, item.offset, place, "file");
    Fields f(rec.content, rec.length, rec.op, item.offset, place);
    if (!item.chunk) {
      if (!on_message(ParseMessage(f))) return;
      continue;
    }
    const ChunkHeader c = internal::ParseChunk(f);
    const std::uint8_t* records = decoder.Records(c, item.offset, place);
    Place inner = place;
    inner.in_chunk = true;
    inner.chunk_offset = item.offset;
    const auto n = static_cast<std::size_t>(c.uncompressed_size);
    for (std::uint64_t at = 0; at < n;) {
      const RecordFrame r = internal::FrameAt(records, n, at, inner, "chunk's records");
      if (r.op == internal::kMessage) {
        Fields g(r.content, r.length, r.op, at, inner);
        if (!on_message(ParseMessage(g))) return;
      }
      at += r.total();
    }
  }
}

}  // namespace tentacle::mcap
