// Reads and validates an MCAP file, from a path (memory-mapped) or from memory: the magic at both
// ends, the framing of every record (inside chunks too), every CRC (data section, summary,
// chunks, attachments), that messages refer to known channels and channels to known schemas, and
// that the summary agrees with the data (Statistics counts, Chunk Index and Message Index offsets
// pointing at the records they name, Summary Offsets at their groups). Any file from any writer
// that keeps the spec reads; a truncated, corrupted or foreign one is McapError naming the path
// and the offset. No middleware.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tentacle/mcap/types.h"

namespace tentacle::mcap {

class Reader {
 public:
  /// Reads and validates `path` (magic, record framing, the footer and summary when present, every
  /// CRC, every chunk decompressed once). A truncated, corrupted or foreign file is
  /// McapError("PATH: offset N: what is wrong"); one that cannot be opened "cannot open PATH: ...".
  explicit Reader(const std::string& path);
  /// Same from memory (for the fuzzer and tests); `name` is used in errors.
  Reader(std::vector<std::uint8_t> bytes, std::string name);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  bool has_summary() const { return has_summary_; }
  const Statistics* statistics() const { return statistics_ ? &*statistics_ : nullptr; }
  /// From the data section and the summary (identical where both have one).
  const std::map<std::uint16_t, SchemaRecord>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, ChannelRecord>& channels() const { return channels_; }
  /// Metadata records in file order.
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>>& metadata() const {
    return metadata_;
  }
  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  /// Messages in the data section, counted while validating.
  std::uint64_t message_count() const { return message_count_; }

  /// Every message in file order, chunks decompressed and CRC-checked; return false to stop.
  void ForEachMessage(const std::function<bool(const MessageView&)>& on_message) const;
  /// The same, skipping every chunk (and top-level message) whose messages all have log times
  /// before `log_time` (ns) without decompressing it: a seek on the chunks' time ranges, which
  /// the constructor checked against the chunk index. Chunks it does not skip are delivered whole,
  /// so earlier messages may still come: the caller filters.
  void ForEachMessageFrom(std::uint64_t log_time,
                          const std::function<bool(const MessageView&)>& on_message) const;

 private:
  struct Item {  // where messages are: a top-level Message record or a Chunk record
    bool chunk = false;
    std::uint64_t offset = 0;    // of the record's opcode
    std::uint64_t end_time = 0;  // the latest log time of its messages, ns
  };
  class Validator;

  void Validate();

  std::string name_;
  std::vector<std::uint8_t> owned_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  void* mapping_ = nullptr;  // munmap'ed by the destructor

  std::string profile_, library_;
  bool has_summary_ = false;
  std::optional<Statistics> statistics_;
  std::map<std::uint16_t, SchemaRecord> schemas_;
  std::map<std::uint16_t, ChannelRecord> channels_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  std::vector<Item> items_;
  std::uint64_t message_count_ = 0;
};

}  // namespace tentacle::mcap
