// What the two dashboard tests share: the URL tentacle-web prints, and dashboard_check.cjs (the
// page in Debian's headless chromium through playwright-core) run with arguments, its JSON
// report back.
#pragma once

#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace tentacle::testing {

/// The first http://127.0.0.1:PORT/ in what `read()` returns, within `timeout`; "" if none.
inline std::string WaitForWebUrl(const std::function<std::string()>& read,
                                 std::chrono::seconds timeout) {
  const std::regex url(R"(tentacle-web: (http://127\.0\.0\.1:[0-9]+/))");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::smatch match;
    const std::string text = read();
    if (std::regex_search(text, match, url)) return match[1];
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return "";
}

/// Runs dashboard_check.cjs with `args`; its report, or {"failures": [why]} when it did not run.
inline nlohmann::json RunDashboardCheck(const std::vector<std::string>& args) {
  const std::string modules = std::string(TENTACLE_NPM_DIR) + "/node_modules";
  struct stat st {};
  if (::stat((modules + "/playwright-core").c_str(), &st) != 0) {
    return {{"failures",
             {"npm packages missing in " + modules + ": run `bash deploy/npm-install.sh " +
              TENTACLE_NPM_DIR + "` (the npm_install test does)"}}};
  }
  if (::stat("/usr/bin/chromium", &st) != 0) {
    return {
        {"failures", {"/usr/bin/chromium is missing: bash deploy/install-deps.sh installs it"}}};
  }
  std::string command = "NODE_PATH='" + modules + "' timeout 120 node '" +
                        std::string(TENTACLE_DASHBOARD_CHECK) + "'";
  for (const auto& a : args) command += " '" + a + "'";
  command += " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {{"failures", {"cannot run " + command}}};
  std::string output;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) {
    output.append(buffer, n);
  }
  const int status = ::pclose(pipe);
  // The report is the last line; anything before it is the browser's own noise.
  const std::size_t start = output.rfind("\n{");
  const std::string last = start == std::string::npos ? output : output.substr(start + 1);
  auto report = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.is_object()) {
    return {{"failures", {"exit " + std::to_string(WEXITSTATUS(status)) + ": " + output}}};
  }
  return report;
}

}  // namespace tentacle::testing
