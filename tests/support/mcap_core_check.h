// Runs Foxglove's official MCAP reader (@mcap/core under Debian's nodejs, through
// libs/mcap/tools/mcap_core_check.cjs) on a file and returns its verdict: exit 0 and a JSON
// report (magic, every CRC, the summary, per-channel counts read through the indexes and by
// streaming), or its error. Shared by mcap_core_reader_test (files of our Writer) and the
// recorder's tests (files tentacle-record made). The npm packages come from the npm_install
// fixture (deploy/npm-install.sh) in the build tree.
#pragma once

#include <string>

namespace tentacle::testing {

struct McapCoreCheck {
  int status = -1;     ///< the checker's exit status (0: valid); -1: it could not run
  std::string output;  ///< its JSON report, or what went wrong
};

/// Checks `path` with the packages in `npm_dir` and the script `check_script`. Adds a gtest
/// failure naming the fix when the packages are missing.
McapCoreCheck RunMcapCoreCheck(const std::string& npm_dir, const std::string& check_script,
                               const std::string& path);

}  // namespace tentacle::testing
