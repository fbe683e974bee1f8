// RunMcapCoreCheck (mcap_core_check.h): node on the check script, its output collected.
#include "mcap_core_check.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>

namespace tentacle::testing {

McapCoreCheck RunMcapCoreCheck(const std::string& npm_dir, const std::string& check_script,
                               const std::string& path) {
  const std::string modules = npm_dir + "/node_modules";
  struct stat st {};
  if (::stat((modules + "/@mcap/core").c_str(), &st) != 0) {
    ADD_FAILURE() << "npm packages missing in " << modules << ": run `bash deploy/npm-install.sh "
                  << npm_dir << "` (the npm_install test does; it needs the npm registry)";
    return {};
  }
  const std::string command =
      "NODE_PATH='" + modules + "' node '" + check_script + "' '" + path + "' 2>&1";
  McapCoreCheck check;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return check;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) {
    check.output.append(buffer, n);
  }
  const int status = ::pclose(pipe);
  check.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return check;
}

}  // namespace tentacle::testing
