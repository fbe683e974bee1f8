// Two passes over the recording: the first decodes every message (so the columns of every
// sequence length that occurs are known, and a bad message stops the export before any file is
// written), the second writes the rows.
#include "tentacle/exporter/csv_export.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "tentacle/cdr/decoder.h"
#include "tentacle/mcap/reader.h"

namespace tentacle::exporter {

namespace {

constexpr std::size_t kMcapColumns = 4;  // log_time_ns, log_time_s, publish_time_ns, publish_time_s

struct Channel {
  const mcap::ChannelRecord* record = nullptr;
  std::string type;
  std::shared_ptr<const cdr::Schema> schema;
  std::unique_ptr<cdr::Decoder> decoder;
  std::uint64_t rows = 0;
  // Laid out after the first pass: where each decoder column goes (its seconds follow it when it
  // is a time in ns), and the row's width.
  std::vector<std::size_t> position;
  std::size_t width = 0;
  std::string path, temp_path;
  std::FILE* file = nullptr;
};

// "header.source_time_ns" -> "header.source_time_s", "t_time_ns[2]" -> "t_time_s[2]".
std::string SecondsName(const std::string& ns_name) {
  std::string name = ns_name;
  const std::size_t at = name.rfind("_time_ns");
  if (at != std::string::npos) name.replace(at, 8, "_time_s");
  return name;
}

std::string ChannelText(const std::string& file, const mcap::ChannelRecord& c) {
  return file + ": channel " + std::to_string(c.id) + " (" + c.topic + ")";
}

// Removes the temporary files of an export that did not finish.
struct TempFiles {
  std::vector<Channel*> channels;
  bool committed = false;
  ~TempFiles() {
    for (Channel* c : channels) {
      if (c->file != nullptr) std::fclose(c->file);
      c->file = nullptr;
      if (!committed && !c->temp_path.empty()) std::remove(c->temp_path.c_str());
    }
  }
};

void Write(Channel& c, const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), c.file) != text.size()) {
    throw ExportError("cannot write " + c.path + ": " + std::strerror(errno));
  }
}

}  // namespace

std::string CsvFileName(std::string_view topic) {
  std::string name;
  for (char ch : topic) {
    const bool keep = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                      (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
    name += keep ? ch : '_';
  }
  while (!name.empty() && (name.front() == '_' || name.front() == '.')) name.erase(0, 1);
  if (name.empty()) name = "topic";
  return name + ".csv";
}

std::string NsToSeconds(std::uint64_t ns) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%llu.%09llu",
                static_cast<unsigned long long>(ns / 1000000000u),
                static_cast<unsigned long long>(ns % 1000000000u));
  return buffer;
}

std::string NsToSeconds(std::int64_t ns) {
  if (ns >= 0) return NsToSeconds(static_cast<std::uint64_t>(ns));
  return "-" + NsToSeconds(static_cast<std::uint64_t>(0) - static_cast<std::uint64_t>(ns));
}

void AppendCsvField(std::string_view cell, std::string& out) {
  const bool quote = cell.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!cell.empty() && (cell.front() == ' ' || cell.back() == ' '));
  if (!quote) {
    out.append(cell);
    return;
  }
  out += '"';
  for (char ch : cell) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
}

std::vector<TopicExport> ExportCsv(const std::string& mcap_path, const std::string& dir,
                                   const ExportOptions& options) {
  std::unique_ptr<mcap::Reader> reader;
  try {
    reader = std::make_unique<mcap::Reader>(mcap_path);
  } catch (const mcap::McapError& e) {
    throw ExportError(e.what());
  }

  // The channels to export, each with the decoder of its schema.
  std::set<std::string> wanted(options.topics.begin(), options.topics.end());
  std::set<std::string> found;
  std::map<std::uint16_t, std::shared_ptr<const cdr::Schema>> schemas;
  std::map<std::uint16_t, Channel> channels;
  for (const auto& [id, record] : reader->channels()) {
    if (!wanted.empty() && !wanted.count(record.topic)) continue;
    found.insert(record.topic);
    const std::string where = ChannelText(mcap_path, record);
    if (record.message_encoding != "cdr") {
      throw ExportError(where + ": message encoding '" + record.message_encoding +
                        "' is not cdr (leave the channel out with --topics)");
    }
    auto schema_it = reader->schemas().find(record.schema_id);
    if (schema_it == reader->schemas().end()) {
      throw ExportError(where + ": no schema (id " + std::to_string(record.schema_id) +
                        "), so its messages cannot be decoded");
    }
    const mcap::SchemaRecord& s = schema_it->second;
    if (s.encoding != "omgidl") {
      throw ExportError(where + ": schema " + std::to_string(s.id) + " (" + s.name +
                        ") has encoding '" + s.encoding + "', not omgidl");
    }
    Channel& c = channels[id];
    c.record = &record;
    c.type = s.name;
    try {
      auto& schema = schemas[s.id];
      if (!schema) {
        auto parsed = std::make_shared<cdr::Schema>();
        parsed->Parse(s.data, "schema " + std::to_string(s.id) + " (" + s.name + ")");
        schema = parsed;
      }
      c.schema = schema;
      c.decoder = std::make_unique<cdr::Decoder>(*c.schema, s.name);
    } catch (const cdr::IdlError& e) {
      schemas.erase(s.id);
      throw ExportError(where + ": " + e.what());
    }
  }
  for (const std::string& topic : wanted) {
    if (found.count(topic)) continue;
    std::string known;
    for (const auto& [id, record] : reader->channels())
      known += (known.empty() ? "" : ", ") + record.topic;
    throw ExportError(mcap_path + ": no channel has topic '" + topic + "' (the file has " +
                      (known.empty() ? std::string("none") : known) + ")");
  }

  // Pass 1: decode everything.
  std::vector<cdr::Cell> row;
  std::string error;
  std::map<std::uint16_t, std::uint64_t> seen_per_channel;
  try {
    reader->ForEachMessage([&](const mcap::MessageView& m) {
      auto it = channels.find(m.channel_id);
      if (it == channels.end()) {
        if (wanted.empty() && !reader->channels().count(m.channel_id)) {
          error = mcap_path + ": a message of channel " + std::to_string(m.channel_id) +
                  ", which the file never defines";
          return false;
        }
        return true;
      }
      Channel& c = it->second;
      try {
        c.decoder->Decode(m.data, m.size, row);
      } catch (const cdr::DecodeError& e) {
        error = ChannelText(mcap_path, *c.record) + ": message " + std::to_string(c.rows + 1) +
                " (log_time " + std::to_string(m.log_time) + "): " + e.what();
        return false;
      }
      ++c.rows;
      return true;
    });
  } catch (const mcap::McapError& e) {
    throw ExportError(e.what());
  }
  if (!error.empty()) throw ExportError(error);

  // Lay the files out.
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw ExportError("cannot create directory " + dir + ": " + ec.message());
  TempFiles temps;
  std::set<std::string> names;
  for (auto& [id, c] : channels) {
    std::string name = CsvFileName(c.record->topic);
    if (!names.insert(name).second) {
      name.insert(name.size() - 4, "_" + std::to_string(id));
      names.insert(name);
    }
    c.path = (std::filesystem::path(dir) / name).string();
    c.temp_path = c.path + ".tmp";
    temps.channels.push_back(&c);
    c.file = std::fopen(c.temp_path.c_str(), "w");
    if (c.file == nullptr) {
      throw ExportError("cannot create " + c.temp_path + ": " + std::strerror(errno));
    }
    const auto& columns = c.decoder->columns();
    c.position.assign(columns.size(), 0);
    std::string header = "log_time_ns,log_time_s,publish_time_ns,publish_time_s";
    c.width = kMcapColumns;
    std::set<std::string> taken;
    for (std::uint32_t i : c.decoder->OrderedColumns()) taken.insert(columns[i].name);
    for (std::uint32_t i : c.decoder->OrderedColumns()) {
      c.position[i] = c.width++;
      header += ',';
      AppendCsvField(columns[i].name, header);
      if (columns[i].time_ns) {
        std::string seconds = SecondsName(columns[i].name);
        if (taken.count(seconds)) seconds = columns[i].name + "_as_s";
        header += ',';
        AppendCsvField(seconds, header);
        ++c.width;
      }
    }
    Write(c, header + "\n");
    c.rows = 0;
  }

  // Pass 2: the rows.
  std::vector<std::string> cells;
  std::string line;
  try {
    reader->ForEachMessage([&](const mcap::MessageView& m) {
      auto it = channels.find(m.channel_id);
      if (it == channels.end()) return true;
      Channel& c = it->second;
      try {
        c.decoder->Decode(m.data, m.size, row);  // decoded in pass 1 already
      } catch (const cdr::DecodeError& e) {
        throw ExportError(ChannelText(mcap_path, *c.record) + ": " + e.what());
      }
      cells.resize(std::max(cells.size(), c.width));
      for (std::size_t i = 0; i < c.width; ++i) cells[i].clear();
      cells[0] = std::to_string(m.log_time);
      cells[1] = NsToSeconds(m.log_time);
      cells[2] = std::to_string(m.publish_time);
      cells[3] = NsToSeconds(m.publish_time);
      const auto& columns = c.decoder->columns();
      for (const cdr::Cell& cell : row) {
        const std::size_t at = c.position[cell.column];
        cdr::AppendText(cell.value, options.enum_numbers, cells[at]);
        if (columns[cell.column].time_ns) {
          cells[at + 1] = cell.value.kind == cdr::Value::Kind::kUint
                              ? NsToSeconds(cell.value.unsigned_integer)
                              : NsToSeconds(cell.value.integer);
        }
      }
      line.clear();
      for (std::size_t i = 0; i < c.width; ++i) {
        if (i > 0) line += ',';
        AppendCsvField(cells[i], line);
      }
      line += '\n';
      Write(c, line);
      ++c.rows;
      return true;
    });
  } catch (const mcap::McapError& e) {
    throw ExportError(e.what());
  }

  std::vector<TopicExport> result;
  for (auto& [id, c] : channels) {
    const int closed = std::fclose(c.file);
    c.file = nullptr;
    if (closed != 0) throw ExportError("cannot write " + c.path + ": " + std::strerror(errno));
  }
  for (auto& [id, c] : channels) {
    if (std::rename(c.temp_path.c_str(), c.path.c_str()) != 0) {
      throw ExportError("cannot rename " + c.temp_path + " to " + c.path + ": " +
                        std::strerror(errno));
    }
    c.temp_path.clear();
    result.push_back({c.record->topic, c.type, c.path, id, c.rows, c.width});
  }
  temps.committed = true;
  return result;
}

}  // namespace tentacle::exporter
