// tentacle-web as a process on its own domain (86) beside two stand-ins of the rig's streams
// (tentacle-demo-source: EMG frames at 1 kHz; tentacle-demo-envelope: envelopes at 250 Hz), and
// Foxglove's own WebSocket client under Debian's nodejs (foxglove_ws_check.cjs, npm packages from
// the npm_install fixture): every catalog topic is advertised as `cdr` with its omgidl schema,
// two subscribed channels arrive at their rates, and their messages decode from the advertised
// schema alone to the publishers' source ids and consecutive sequence numbers. tentacle-web then
// stops on SIGTERM with exit 0, naming its CPU.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/textio/lines.h"

namespace tentacle::testing {
namespace {

const std::string kDomain = "86";
const std::string kEmgRaw = "tentacle/emg/raw";
const std::string kEnvelope = "tentacle/emg/envelope";

std::string ReadText(const std::string& path) {
  std::string text, error;
  textio::ReadWholeFile(path, &text, &error);  // "" when missing
  return text;
}

// The ws:// URL tentacle-web prints once it listens (its log is stderr), within `timeout`.
std::string WaitForUrl(const std::string& log, std::chrono::seconds timeout) {
  const std::regex url(R"(Foxglove: (ws://127\.0\.0\.1:[0-9]+))");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::smatch match;
    const std::string text = ReadText(log);
    if (std::regex_search(text, match, url)) return match[1];
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return "";
}

// Runs the Foxglove client script; its JSON report, or a report holding the error.
nlohmann::json RunClient(const std::string& url, int seconds) {
  const std::string modules = std::string(TENTACLE_NPM_DIR) + "/node_modules";
  struct stat st {};
  if (::stat((modules + "/@foxglove/ws-protocol").c_str(), &st) != 0) {
    return {{"error", "npm packages missing in " + modules + ": run `bash deploy/npm-install.sh " +
                          TENTACLE_NPM_DIR + "` (the npm_install test does)"}};
  }
  const std::string command = "NODE_PATH='" + modules + "' timeout 60 node '" +
                              TENTACLE_FOXGLOVE_CHECK + "' '" + url + "' " +
                              std::to_string(seconds) + " " + kEmgRaw + " " + kEnvelope + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {{"error", "cannot run " + command}};
  std::string output;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) {
    output.append(buffer, n);
  }
  const int status = ::pclose(pipe);
  const auto report = nlohmann::json::parse(output, nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.is_object()) {
    return {{"error", "exit " + std::to_string(WEXITSTATUS(status)) + ": " + output}};
  }
  return report;
}

class FoxgloveWsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_);
    source_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-demo-source"),
        std::vector<std::string>{"--domain", kDomain, "--transport", "local", "--rate", "1000",
                                 "--channels", "4", "--name", "websrc"},
        std::vector<std::string>{}, dir_ + "/source.log");
    envelope_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-demo-envelope"),
        std::vector<std::string>{"--domain", kDomain, "--transport", "local", "--rate", "250",
                                 "--name", "webenv"},
        std::vector<std::string>{}, dir_ + "/envelope.log");
  }
  const std::string dir_ = ::testing::TempDir() + "/foxglove_ws_test_" + std::to_string(getpid());
  std::unique_ptr<ChildProcess> source_, envelope_;
};

TEST_F(FoxgloveWsTest, FoxglovesClientSeesEveryTopicReceivesAtTheRatesAndDecodes) {
  const std::string log = dir_ + "/web.log";
  ChildProcess web(BinPath("tentacle-web"),
                   {"--domain", kDomain, "--transport", "local", "--port", "0"}, {}, log);
  const std::string url = WaitForUrl(log, std::chrono::seconds(20));
  ASSERT_FALSE(url.empty()) << ReadText(log);

  // tentacle-web creates a topic's reader when the client subscribes (docs/web.md).
  const auto report = RunClient(url, 6);
  ASSERT_FALSE(report.contains("error")) << report.dump(2);

  EXPECT_EQ(report["serverInfo"]["name"], "tentacle-web");
  EXPECT_TRUE(report["serverInfo"]["capabilities"].empty()) << "read-only";
  // Every catalog topic, once, as cdr with its omgidl schema, and the dashboard's JSON channel.
  ASSERT_EQ(report["channels"].size(), msg::kTopicCatalog.size() + 1) << report["channels"].dump();
  int dashboards = 0;
  for (const auto& channel : report["channels"]) {
    if (channel["topic"] != "tentacle/web/dashboard") continue;
    ++dashboards;
    EXPECT_EQ(channel["encoding"], "json");
    EXPECT_EQ(channel["schemaEncoding"], "jsonschema");
  }
  EXPECT_EQ(dashboards, 1);
  for (const auto& entry : msg::kTopicCatalog) {
    int found = 0;
    for (const auto& channel : report["channels"]) {
      if (channel["topic"] != std::string(entry.topic)) continue;
      ++found;
      EXPECT_EQ(channel["encoding"], "cdr") << entry.topic;
      EXPECT_EQ(channel["schemaEncoding"], "omgidl") << entry.topic;
      EXPECT_EQ(channel["schemaName"], std::string(entry.type_name)) << entry.topic;
      EXPECT_EQ(channel["schema"], std::string(entry.idl)) << entry.topic;
    }
    EXPECT_EQ(found, 1) << entry.topic;
  }
  EXPECT_TRUE(report["statuses"].empty()) << report["statuses"].dump();

  // The rates, from the server's receive times (within 3 %).
  const std::pair<std::string, double> rates[] = {{kEmgRaw, 1000.0}, {kEnvelope, 250.0}};
  for (const auto& [topic, rate_hz] : rates) {
    const auto& t = report["topics"][topic];
    ASSERT_TRUE(t.is_object()) << topic << ": " << report["topics"].dump();
    EXPECT_GT(t["count"].get<int>(), static_cast<int>(rate_hz * 5)) << topic;
    EXPECT_NEAR(t["rate_hz"].get<double>(), rate_hz, rate_hz * 0.03) << topic;
    EXPECT_TRUE(t["errors"].empty()) << topic << ": " << t["errors"].dump();
  }
  // Decoded from the advertised schema alone: the source ids and consecutive sequence numbers.
  const std::pair<std::string, std::string> sources[] = {{kEmgRaw, "websrc"},
                                                         {kEnvelope, "webenv"}};
  for (const auto& [topic, source] : sources) {
    const auto& decoded = report["topics"][topic]["decoded"];
    ASSERT_EQ(decoded.size(), 20u) << topic;
    for (std::size_t i = 0; i < decoded.size(); ++i) {
      EXPECT_EQ(decoded[i]["source_id"], source) << topic;
      if (i > 0) {
        EXPECT_EQ(decoded[i]["sequence_number"].get<std::uint64_t>(),
                  decoded[i - 1]["sequence_number"].get<std::uint64_t>() + 1)
            << topic << " message " << i;
      }
    }
  }
  EXPECT_EQ(report["topics"][kEmgRaw]["decoded"][0]["channel_count"], 4);

  ASSERT_TRUE(web.Signal(SIGTERM));
  const auto status = web.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << ReadText(log);
  EXPECT_NE(ReadText(log).find("% of a core"), std::string::npos) << ReadText(log);
  EXPECT_TRUE(source_->running() && envelope_->running()) << "the streams ran on";
}

TEST_F(FoxgloveWsTest, ABusyPortOrABadFlagExitsNamingIt) {
  const std::string first_log = dir_ + "/first.log";
  ChildProcess first(BinPath("tentacle-web"),
                     {"--domain", kDomain, "--transport", "local", "--port", "0"}, {}, first_log);
  const std::string url = WaitForUrl(first_log, std::chrono::seconds(20));
  ASSERT_FALSE(url.empty()) << ReadText(first_log);
  const std::string port = url.substr(url.rfind(':') + 1);
  const std::string log = dir_ + "/second.log";
  ChildProcess second(BinPath("tentacle-web"),
                      {"--domain", kDomain, "--transport", "local", "--port", port}, {}, log);
  const auto status = second.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 1);
  EXPECT_NE(ReadText(log).find("127.0.0.1:" + port), std::string::npos) << ReadText(log);

  const std::string bad_log = dir_ + "/bad.log";
  ChildProcess bad(BinPath("tentacle-web"), {"--port", "70000"}, {}, bad_log);
  const auto bad_status = bad.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(bad_status.has_value());
  EXPECT_EQ(*bad_status, 2);
  EXPECT_NE(ReadText(bad_log).find("--port"), std::string::npos) << ReadText(bad_log);
}

}  // namespace
}  // namespace tentacle::testing
