// The kernel-worker boost on this machine's real /proc: where the process may (root), every
// unbound kworker runs under SCHED_FIFO while the boost lives and under the default scheduler
// again after it; where it may not, it says why and changes nothing.
#include <gtest/gtest.h>
#include <sched.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "tentacle/launch/kernel_workers.h"

namespace tentacle::launch {
namespace {

std::vector<int> UnboundWorkers() {
  std::vector<int> tids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream comm(entry.path() / "comm");
    std::string name;
    if (std::getline(comm, name) && name.rfind("kworker/u", 0) == 0) tids.push_back(std::stoi(pid));
  }
  return tids;
}

TEST(KernelWorkerBoost, RaisesUnboundWorkersAndPutsThemBack) {
  std::vector<int> before;
  for (int tid : UnboundWorkers()) {
    if (sched_getscheduler(tid) == SCHED_OTHER) before.push_back(tid);
  }
  // Workers already under SCHED_FIFO (a rig left them so when its launcher was killed) are not
  // the boost's to change or to put back.
  if (before.empty()) GTEST_SKIP() << "no unbound kernel worker under the default scheduler";
  std::vector<int> raised;
  {
    KernelWorkerBoost boost(1, "/proc", 50);
    if (boost.raised() == 0) {
      EXPECT_FALSE(boost.problem().empty());  // refused: it says why
      GTEST_SKIP() << boost.problem();
    }
    for (int tid : before) {
      if (sched_getscheduler(tid) == SCHED_FIFO) raised.push_back(tid);
    }
    EXPECT_FALSE(raised.empty());
    sched_param param{};
    ASSERT_EQ(sched_getparam(raised.front(), &param), 0);
    EXPECT_EQ(param.sched_priority, 1);
  }
  int still_fifo = 0;
  for (int tid : raised) {
    const int policy = sched_getscheduler(tid);
    if (policy == SCHED_FIFO) ++still_fifo;
  }
  EXPECT_EQ(still_fifo, 0) << "the boost must put back every thread it raised";
}

TEST(KernelWorkerBoost, AnEmptyProcChangesNothing) {
  const auto root = std::filesystem::temp_directory_path() / "tentacle-empty-proc";
  std::filesystem::create_directories(root / "123");
  std::ofstream(root / "123" / "comm") << "bash\n";
  KernelWorkerBoost boost(1, root.string(), 50);
  EXPECT_EQ(boost.raised(), 0);
  EXPECT_EQ(boost.problem(), "");
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace tentacle::launch
