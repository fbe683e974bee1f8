// tentacle-export: an MCAP recording (tentacle-record's, or any file of cdr channels with omgidl
// schemas) as one CSV per topic, for analysis (libs/exporter; docs/recording.md "Export and
// analysis"). The schemas come from the file, so recordings of older or newer IDL export too.
//
// Exit codes: 0 done; 1 bad input (a missing, foreign or corrupt file, a schema or message that
// cannot be decoded, a directory or file that cannot be written); 2 bad command line.
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/app/cli.h"
#include "tentacle/exporter/csv_export.h"

namespace {

constexpr const char* kSummary =
    "Writes one CSV per topic of an MCAP recording into DIR: every member flattened\n"
    "(header.source_time_ns, intensity[3], endpoints[0].topic), the MCAP log_time and\n"
    "publish_time and every *_time_ns also in s, enums as names.\n"
    "Exit codes: 0 done, 1 bad input or write error, 2 bad command line.";

std::vector<std::string> SplitTopics(const std::string& list) {
  std::vector<std::string> topics;
  std::stringstream in(list);
  for (std::string topic; std::getline(in, topic, ',');) {
    if (!topic.empty()) topics.push_back(topic);
  }
  return topics;
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::Cli cli("tentacle-export", kSummary);
  std::vector<std::string> files;
  std::string csv_dir, topics;
  bool enum_numbers = false;
  cli.flags().AllowPositional("FILE", "the MCAP recording", &files);
  cli.flags().AddString("csv", "directory the CSV files go to (created when missing)", &csv_dir);
  cli.flags().AddString("topics", "comma-separated topics to export (default: every one)", &topics);
  cli.flags().AddBool("enum-numbers", "write enums as their numbers, not their names",
                      &enum_numbers);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (files.size() != 1) return cli.UsageError("give exactly one FILE (the MCAP recording)");
  if (csv_dir.empty()) return cli.UsageError("--csv DIR is required");

  tentacle::exporter::ExportOptions options;
  options.topics = SplitTopics(topics);
  options.enum_numbers = enum_numbers;
  try {
    for (const auto& t : tentacle::exporter::ExportCsv(files[0], csv_dir, options)) {
      std::printf("%s (%s): %llu rows, %zu columns -> %s\n", t.topic.c_str(), t.type.c_str(),
                  static_cast<unsigned long long>(t.rows), t.columns, t.path.c_str());
    }
  } catch (const tentacle::exporter::ExportError& e) {
    spdlog::error("{}", e.what());
    return tentacle::app::kExitFailure;
  }
  return 0;
}
