// A machine whose /dev/shm is small and holds what killed processes left (domain 92): in a mount
// namespace of its own, the test puts a 10 MiB tmpfs on /dev/shm with two dead Fast DDS segments
// in it (4.6 MB each, their lock files free, as a SIGKILL leaves them). The first participant
// removes them; with the room still short of two participants' (shared_memory.h), each process
// says so and talks over UDP on 127.0.0.1: the 1 kHz stream flows from tentacle-demo-source to
// tentacle-demo-relay, no process dies of SIGBUS (what Fast DDS does when a tmpfs is full), and
// `--transport shm`, which has no other way, is an error naming /dev/shm. Needs root (a mount
// namespace); otherwise skipped.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <utime.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "monitor_stream.h"
#include "process.h"

namespace tentacle::testing {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kDomain = "92";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A segment left by a killed participant: its pages written (as Fast DDS's are), its lock file
// free, both a minute old.
void DeadSegment(const std::string& id) {
  const std::string path = std::string("/dev/shm/fastrtps_") + id;
  std::ofstream(path) << std::string(4588064, '\0');
  std::ofstream(path + "_el");
  const std::time_t then = std::time(nullptr) - 60;
  const utimbuf times{then, then};
  utime(path.c_str(), &times);
  utime((path + "_el").c_str(), &times);
}

bool Exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

TEST(SharedMemoryRoom, ASmallShmWithLeftoversFallsBackToUdpInsteadOfSigbus) {
  // First, before any thread: unshare() refuses a multi-threaded process.
  if (unshare(CLONE_NEWNS) != 0) {
    GTEST_SKIP() << "no mount namespace (" << std::strerror(errno) << "): needs root";
  }
  ASSERT_EQ(mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr), 0) << std::strerror(errno);
  ASSERT_EQ(mount("tmpfs", "/dev/shm", "tmpfs", 0, "size=10m,mode=1777"), 0)
      << std::strerror(errno);
  DeadSegment("00000000000dead1");
  DeadSegment("00000000000dead2");

  const std::string dir = ::testing::TempDir() + "/shm_room_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::vector<std::string> common = {"--domain", kDomain, "--log-level", "info"};
  std::vector<std::string> relay_args = common;
  ChildProcess relay(BinPath("tentacle-demo-relay"), relay_args, {}, dir + "/relay.stderr");
  // The relay's participant exists once it has logged; the source then finds the room cleared.
  for (int i = 0; i < 100 && Slurp(dir + "/relay.stderr").find("UDP only") == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(milliseconds(50));
  }
  std::vector<std::string> source_args = common;
  source_args.insert(source_args.end(), {"--rate", "1000"});
  ChildProcess source(BinPath("tentacle-demo-source"), source_args, {}, dir + "/source.stderr");
  MonitorStream monitor(kDomain);

  auto flowing = monitor.WaitFor(
      [](const json& s) {
        const json* r = FindEndpoint(s, "demo-relay", "tentacle/emg/raw", "reader");
        return r != nullptr && (*r)["rate_hz"].get<double>() > 900;
      },
      milliseconds(20000));
  EXPECT_TRUE(flowing.has_value()) << "no 1 kHz stream from the source to the relay";

  EXPECT_TRUE(relay.running()) << "the relay died";
  EXPECT_TRUE(source.running()) << "the source died";
  EXPECT_EQ(source.Stop(), 0);
  EXPECT_EQ(relay.Stop(), 0);

  const std::string relay_log = Slurp(dir + "/relay.stderr");
  const std::string source_log = Slurp(dir + "/source.stderr");
  EXPECT_NE(relay_log.find("removed 2 shared-memory segment(s) of dead Fast DDS processes from "
                           "/dev/shm"),
            std::string::npos)
      << relay_log;
  EXPECT_FALSE(Exists("/dev/shm/fastrtps_00000000000dead1"));
  EXPECT_FALSE(Exists("/dev/shm/fastrtps_00000000000dead2_el"));
  for (const std::string* log : {&relay_log, &source_log}) {
    EXPECT_NE(log->find("/dev/shm has"), std::string::npos) << *log;
    EXPECT_NE(log->find("this process talks over UDP only"), std::string::npos) << *log;
  }

  // Shared memory only, and no room for it: an error naming the folder, not a crash.
  ChildProcess shm_only(BinPath("tentacle-demo-source"),
                        {"--domain", kDomain, "--transport", "shm", "--duration", "1"}, {},
                        dir + "/shm.stderr");
  const auto status = shm_only.Wait(milliseconds(10000));
  ASSERT_TRUE(status.has_value());
  EXPECT_NE(*status, 0);
  EXPECT_LT(*status, 128) << "killed by a signal";
  const std::string shm_log = Slurp(dir + "/shm.stderr");
  EXPECT_NE(shm_log.find("transport 'shm': /dev/shm has"), std::string::npos) << shm_log;
}

}  // namespace
}  // namespace tentacle::testing
