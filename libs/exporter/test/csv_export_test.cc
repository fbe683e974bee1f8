// ExportCsv on recordings written with tentacle::mcap::Writer from real serialized samples: one
// CSV per topic with a row per message, the MCAP times and every *_time_ns also in exact seconds,
// enums by name (or number), sequences as wide as the longest; and bad recordings (missing,
// foreign, cut short, a schema that does not parse, a schema that does not fit the payloads, a
// channel that is not cdr, a topic the file lacks) are ExportErrors that name what is wrong and
// leave no CSV behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tentacle/exporter/csv_export.h"
#include "tentacle/mcap/writer.h"
#include "test_recording.h"

namespace tentacle::exporter {
namespace {

namespace fs = std::filesystem;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Cell(std::size_t row, const std::string& column) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == column) return rows.at(row).at(i);
    }
    ADD_FAILURE() << "no column " << column;
    return "";
  }
  bool Has(const std::string& column) const {
    return std::find(header.begin(), header.end(), column) != header.end();
  }
};

// Our CSV has no quoted cells in these files (no commas in the test's strings).
Csv ReadCsv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  Csv csv;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  if (std::getline(in, line)) csv.header = split(line);
  while (std::getline(in, line)) {
    csv.rows.push_back(split(line));
    EXPECT_EQ(csv.rows.back().size(), csv.header.size()) << path << ": " << line;
  }
  return csv;
}

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("exporter_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string ErrorOf(const std::string& file, ExportOptions options = {}) {
    try {
      ExportCsv(file, Path("out"), options);
      return "";
    } catch (const ExportError& e) {
      EXPECT_FALSE(fs::exists(Path("out")) && !fs::is_empty(Path("out")))
          << "a failed export left files behind";
      return e.what();
    }
  }

  fs::path dir_;
};

TEST_F(ExportTest, OneCsvPerTopicWithEveryMemberAndTimesInSeconds) {
  for (bool compress : {true, false}) {
    const std::string file = Path(compress ? "zstd.mcap" : "plain.mcap");
    const auto recording = testing::WriteGraspRecording(file, compress);
    const auto exported = ExportCsv(file, Path("out"));
    ASSERT_EQ(exported.size(), recording.messages_per_topic.size());
    for (const TopicExport& t : exported) {
      EXPECT_EQ(t.rows, recording.messages_per_topic.at(t.topic)) << t.topic;
      EXPECT_EQ(fs::path(t.path).parent_path(), fs::path(Path("out")));
      const Csv csv = ReadCsv(t.path);
      EXPECT_EQ(csv.rows.size(), t.rows) << t.topic;
      EXPECT_EQ(csv.header.size(), t.columns);
      EXPECT_EQ(std::vector<std::string>(csv.header.begin(), csv.header.begin() + 4),
                (std::vector<std::string>{"log_time_ns", "log_time_s", "publish_time_ns",
                                          "publish_time_s"}))
          << t.topic;
      // Every topic type has a Header (after its @key member, if any), its times also in s.
      const auto at = std::find(csv.header.begin(), csv.header.end(), "header.source_time_ns");
      ASSERT_NE(at, csv.header.end()) << t.topic;
      EXPECT_EQ(*(at - 2), "header.source_id");
      EXPECT_EQ(*(at + 1), "header.source_time_s");
      EXPECT_EQ(*(at + 2), "header.origin_time_ns");
      EXPECT_EQ(*(at + 3), "header.origin_time_s");
    }
    EXPECT_FALSE(fs::exists(Path("out/tentacle_emg_envelope.csv.tmp")));

    const Csv motor = ReadCsv(Path("out/tentacle_actuation_motor_state.csv"));
    ASSERT_EQ(motor.header[0], "log_time_ns");
    EXPECT_EQ(motor.Cell(0, "motor_id"), "1");
    EXPECT_EQ(motor.Cell(1, "motor_id"), "2");
    EXPECT_EQ(motor.Cell(0, "header.source_time_ns"), std::to_string(testing::kStartNs));
    EXPECT_EQ(motor.Cell(0, "header.source_time_s"), "1765000000.123456789");
    EXPECT_EQ(motor.Cell(0, "publish_time_s"), "1765000000.123456789");
    EXPECT_EQ(motor.Cell(0, "log_time_s"), "1765000000.123496789");  // received 40 us later
    EXPECT_EQ(motor.Cell(0, "bus_time_s"), "1765000000.123356789");
    EXPECT_EQ(motor.Cell(0, "header.source_id"), "test");
    EXPECT_EQ(motor.Cell(0, "lifecycle"), "ACTUATOR_ACTIVE");
    EXPECT_EQ(motor.Cell(0, "torque_enabled"), "1");
    EXPECT_EQ(motor.Cell(0, "stop_reason"), "STOP_NO_COMMAND");
    EXPECT_TRUE(motor.Has("goal_write_time_s"));

    const Csv contact = ReadCsv(Path("out/tentacle_detection_contact.csv"));
    ASSERT_EQ(contact.rows.size(), 2u);
    EXPECT_EQ(contact.Cell(0, "kind"), "CONTACT_DETECTED");
    EXPECT_EQ(contact.Cell(1, "kind"), "CONTACT_RELEASED");
    EXPECT_EQ(contact.Cell(0, "slope_ma_s"), "850");
    EXPECT_EQ(contact.Cell(0, "detection_time_s"), "1765000001.921456789");

    const Csv tactors = ReadCsv(Path("out/tentacle_haptics_tactor_command.csv"));
    EXPECT_TRUE(tactors.Has("intensity[7]"));
    EXPECT_FALSE(tactors.Has("intensity[8]"));

    // Health's endpoints: three in the last sample, so columns up to endpoints[2].
    const Csv health = ReadCsv(Path("out/tentacle_health.csv"));
    ASSERT_EQ(health.rows.size(), 3u);
    EXPECT_EQ(health.Cell(0, "endpoints.length"), "1");
    EXPECT_EQ(health.Cell(0, "endpoints[0].topic"), "tentacle/emg/raw");
    EXPECT_EQ(health.Cell(0, "endpoints[2].topic"), "");
    EXPECT_EQ(health.Cell(2, "endpoints[2].rate_hz"), "1000");
    EXPECT_FALSE(health.Has("endpoints[3].topic"));
    EXPECT_EQ(health.Cell(0, "metrics.length"), "0");
    fs::remove_all(Path("out"));
  }
}

TEST_F(ExportTest, TopicsAndEnumNumbers) {
  const std::string file = Path("r.mcap");
  testing::WriteGraspRecording(file);
  ExportOptions options;
  options.topics = {"tentacle/detection/contact"};
  options.enum_numbers = true;
  const auto exported = ExportCsv(file, Path("out"), options);
  ASSERT_EQ(exported.size(), 1u);
  EXPECT_EQ(exported[0].type, "tentacle::msg::ContactEvent");
  EXPECT_EQ(ReadCsv(exported[0].path).Cell(1, "kind"), "1");
  EXPECT_EQ(std::distance(fs::directory_iterator(Path("out")), fs::directory_iterator()), 1);
  fs::remove_all(Path("out"));
  options.topics = {"tentacle/nope"};
  const std::string error = ErrorOf(file, options);
  EXPECT_NE(error.find("no channel has topic 'tentacle/nope' (the file has tentacle/emg/envelope,"),
            std::string::npos)
      << error;
}

TEST_F(ExportTest, BadFilesAreErrorsNamingWhatIsWrong) {
  const std::string missing = ErrorOf(Path("missing.mcap"));
  EXPECT_NE(missing.find(Path("missing.mcap")), std::string::npos) << missing;

  const std::string foreign = Path("foreign.mcap");
  std::ofstream(foreign) << "t_s,current_ma\n0.0,12\n";
  const std::string foreign_error = ErrorOf(foreign);
  EXPECT_NE(foreign_error.find("offset 0"), std::string::npos) << foreign_error;

  const std::string good = Path("good.mcap");
  testing::WriteGraspRecording(good, false);
  const auto size = fs::file_size(good);
  const std::string cut = Path("cut.mcap");
  fs::copy_file(good, cut);
  fs::resize_file(cut, size / 2);
  const std::string cut_error = ErrorOf(cut);
  EXPECT_NE(cut_error.find("cut.mcap"), std::string::npos) << cut_error;
  EXPECT_NE(cut_error.find("offset"), std::string::npos) << cut_error;
}

// A one-channel file with the given schema and payloads.
void WriteFile(const std::string& path, const std::string& schema_name, const std::string& idl,
               const std::string& encoding, const std::vector<std::vector<std::uint8_t>>& payloads,
               const std::string& schema_encoding = "omgidl") {
  mcap::Writer w(path);
  const auto schema = w.AddSchema(schema_name, schema_encoding, idl);
  const auto channel = w.AddChannel(schema, "tentacle/test", encoding);
  std::uint32_t seq = 0;
  for (const auto& p : payloads) {
    ++seq;
    w.Write(channel, seq, 1000 * seq, 1000 * seq, p.data(), p.size());
  }
  w.Close();
}

TEST_F(ExportTest, SchemasThatDoNotFitAreErrorsNamingTheChannel) {
  const std::vector<std::uint8_t> ok = {0, 1, 0, 0, 7, 0, 0, 0};
  const std::vector<std::uint8_t> cut = {0, 1, 0, 0, 7, 0};
  const std::string idl = "module m { struct S { long v; }; };";

  WriteFile(Path("a.mcap"), "m::S", "module m { struct S { long v };", "cdr", {ok});
  EXPECT_EQ(ErrorOf(Path("a.mcap")), Path("a.mcap") +
                                         ": channel 1 (tentacle/test): schema 1 (m::S)"
                                         ":1:30: expected ';', found '}'");
  WriteFile(Path("b.mcap"), "m::T", idl, "cdr", {ok});
  EXPECT_EQ(ErrorOf(Path("b.mcap")), Path("b.mcap") +
                                         ": channel 1 (tentacle/test): unknown type "
                                         "'m::T' (the IDL defines m::S)");
  WriteFile(Path("c.mcap"), "m::S", idl, "cdr", {ok, ok, cut});
  EXPECT_EQ(ErrorOf(Path("c.mcap")),
            Path("c.mcap") +
                ": channel 1 (tentacle/test): message 3 (log_time 3000): m::S: v: "
                "offset 4: truncated: needs 4 bytes, 2 remain");
  WriteFile(Path("d.mcap"), "m::S", idl, "json", {ok});
  EXPECT_EQ(ErrorOf(Path("d.mcap")), Path("d.mcap") +
                                         ": channel 1 (tentacle/test): message "
                                         "encoding 'json' is not cdr (leave the "
                                         "channel out with --topics)");
  WriteFile(Path("e.mcap"), "m::S", idl, "cdr", {ok}, "ros2msg");
  EXPECT_EQ(ErrorOf(Path("e.mcap")), Path("e.mcap") +
                                         ": channel 1 (tentacle/test): schema 1 "
                                         "(m::S) has encoding 'ros2msg', not omgidl");
  WriteFile(Path("f.mcap"), "m::S", idl, "cdr", {ok});
  ExportCsv(Path("f.mcap"), Path("out"));
  EXPECT_EQ(ReadCsv(Path("out/tentacle_test.csv")).Cell(0, "v"), "7");
}

TEST(ExportText, SecondsFileNamesAndCsvFields) {
  EXPECT_EQ(NsToSeconds(std::int64_t{1765999999123456789}), "1765999999.123456789");
  EXPECT_EQ(NsToSeconds(std::int64_t{-5}), "-0.000000005");
  EXPECT_EQ(NsToSeconds(std::int64_t{0}), "0.000000000");
  EXPECT_EQ(NsToSeconds(std::numeric_limits<std::int64_t>::min()), "-9223372036.854775808");
  EXPECT_EQ(NsToSeconds(std::numeric_limits<std::uint64_t>::max()), "18446744073.709551615");
  EXPECT_EQ(CsvFileName("tentacle/emg/raw"), "tentacle_emg_raw.csv");
  EXPECT_EQ(CsvFileName("/rt/a b"), "rt_a_b.csv");
  EXPECT_EQ(CsvFileName("///"), "topic.csv");
  std::string out;
  AppendCsvField("plain", out);
  out += ',';
  AppendCsvField("a,b \"c\"", out);
  out += ',';
  AppendCsvField(" padded", out);
  EXPECT_EQ(out, "plain,\"a,b \"\"c\"\"\",\" padded\"");
}

}  // namespace
}  // namespace tentacle::exporter
