// tentacle-export run as a process on a grasp recording written with tentacle::mcap::Writer from
// real serialized samples: one CSV per topic and a line per topic on stdout; exit code 1 naming
// the file for a missing, foreign or cut recording, 2 for a bad command line. Then
// deploy/plot-recording.py turns the export into a PNG (checked by its magic and its size).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "test_recording.h"

namespace tentacle {
namespace {

namespace fs = std::filesystem;
using testing::ChildProcess;

struct Result {
  int exit_code = -1;
  std::vector<std::string> out;
  std::string err;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class ExportToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("export_tool_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  Result Run(const std::string& program, const std::vector<std::string>& args) {
    const std::string err_path = Path("stderr.txt");
    Result r;
    {
      ChildProcess child(program, args, {}, err_path);
      const auto code = child.Wait(std::chrono::seconds(120));
      EXPECT_TRUE(code.has_value()) << program << " did not finish in 120 s";
      r.exit_code = code.value_or(-1);
      while (child.NextLine(std::chrono::seconds(5))) {
      }
      r.out = child.AllLines();
    }
    r.err = ReadAll(err_path);
    return r;
  }
  Result Export(const std::vector<std::string>& args) {
    return Run(testing::BinPath("tentacle-export"), args);
  }

  fs::path dir_;
};

TEST_F(ExportToolTest, ExportsEveryTopicAndThePlotIsMade) {
  const std::string file = Path("grasp.mcap");
  const auto recording = exporter::testing::WriteGraspRecording(file);
  const Result r = Export({file, "--csv", Path("csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.size(), recording.messages_per_topic.size());
  for (const auto& [topic, count] : recording.messages_per_topic) {
    std::string name = topic;
    for (char& c : name) c = c == '/' ? '_' : c;
    const std::string csv = Path("csv/" + name + ".csv");
    EXPECT_TRUE(fs::exists(csv)) << csv;
    std::ifstream in(csv);
    std::size_t lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    EXPECT_EQ(lines, count + 1) << csv;  // the header, then a row per message
    bool listed = false;
    for (const auto& line : r.out) {
      listed = listed || line.rfind(topic + " (", 0) == 0;
    }
    EXPECT_TRUE(listed) << topic << " not in the tool's output";
  }

  const std::string png = Path("grasp.png");
  const Result plot =
      Run("/usr/bin/python3", {std::string(TENTACLE_SOURCE_DIR) + "/deploy/plot-recording.py",
                               Path("csv"), "-o", png, "--title", "grasp"});
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  const std::string bytes = ReadAll(png);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // Four panels of lines at 1320 x 1210 pixels: far more than an empty figure's few kB.
  EXPECT_GT(bytes.size(), 60000u);
  if (const char* keep = std::getenv("TENTACLE_KEEP_PLOT"))
    fs::copy_file(png, keep, fs::copy_options::overwrite_existing);
}

TEST_F(ExportToolTest, BadInputExitsOneNamingTheFile) {
  const Result missing = Export({Path("none.mcap"), "--csv", Path("csv")});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find(Path("none.mcap")), std::string::npos) << missing.err;

  std::ofstream(Path("foreign.mcap")) << "not a recording\n";
  const Result foreign = Export({Path("foreign.mcap"), "--csv", Path("csv")});
  EXPECT_EQ(foreign.exit_code, 1);
  EXPECT_NE(foreign.err.find("offset 0"), std::string::npos) << foreign.err;

  exporter::testing::WriteGraspRecording(Path("good.mcap"), false);
  fs::copy_file(Path("good.mcap"), Path("cut.mcap"));
  fs::resize_file(Path("cut.mcap"), fs::file_size(Path("good.mcap")) / 3);
  const Result cut = Export({Path("cut.mcap"), "--csv", Path("csv")});
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_NE(cut.err.find("cut.mcap"), std::string::npos) << cut.err;
  EXPECT_FALSE(fs::exists(Path("csv"))) << "a failed export left a directory behind";

  const Result topic = Export({Path("good.mcap"), "--csv", Path("csv"), "--topics", "x/y"});
  EXPECT_EQ(topic.exit_code, 1);
  EXPECT_NE(topic.err.find("no channel has topic 'x/y'"), std::string::npos) << topic.err;
}

TEST_F(ExportToolTest, BadCommandLinesExitTwo) {
  EXPECT_EQ(Export({}).exit_code, 2);
  EXPECT_EQ(Export({Path("a.mcap")}).exit_code, 2);
  EXPECT_EQ(Export({Path("a.mcap"), Path("b.mcap"), "--csv", Path("csv")}).exit_code, 2);
  EXPECT_EQ(Export({"--csv", Path("csv"), "--bogus"}).exit_code, 2);
  const Result help = Export({"--help"});
  EXPECT_EQ(help.exit_code, 0);
}

}  // namespace
}  // namespace tentacle
