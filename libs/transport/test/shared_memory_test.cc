// RemoveDeadSegments on a folder of its own: a segment whose lock file nobody holds (its process
// was killed) goes, with its lock; a held one, a just-created one and the ports stay.
#include "tentacle/transport/shared_memory.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utime.h>

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace tentacle::transport {
namespace {

class SharedMemoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char templ[] = "/tmp/tentacle-shm-test-XXXXXX";
    ASSERT_NE(mkdtemp(templ), nullptr);
    dir_ = templ;
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }

  // A file of `bytes` bytes written out (so it takes room), `age_s` seconds old.
  std::string Make(const std::string& name, std::size_t bytes, int age_s) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << std::string(bytes, 'x');
    const std::time_t then = std::time(nullptr) - age_s;
    utimbuf times{then, then};
    utime(path.c_str(), &times);
    return path;
  }
  bool Exists(const std::string& name) const {
    struct stat st {};
    return stat((dir_ + "/" + name).c_str(), &st) == 0;
  }

  std::string dir_;
};

TEST_F(SharedMemoryTest, RemovesOnlyTheSegmentsOfDeadParticipants) {
  // Dead: nobody holds the lock, created a minute ago.
  Make("fastrtps_0123456789abcdef", 64 * 1024, 60);
  Make("fastrtps_0123456789abcdef_el", 0, 60);
  // Alive: its lock is held (by this test, as a participant holds its own).
  Make("fastrtps_fedcba9876543210", 4096, 60);
  const std::string held = Make("fastrtps_fedcba9876543210_el", 0, 60);
  const int fd = open(held.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  // Just created: its owner may not have locked it yet.
  Make("fastrtps_00000000000000aa", 4096, 0);
  Make("fastrtps_00000000000000aa_el", 0, 0);
  // A port and a data-sharing pool: never touched.
  Make("fastrtps_port7411", 4096, 60);
  Make("fastrtps_port7411_el", 0, 60);
  Make("fast_datasharing_01.0f.78.fd.94.1e.65.a4.00.00.00.00_0.0.2.3", 4096, 60);
  // Not a segment name: 15 hex digits.
  Make("fastrtps_0123456789abcde", 4096, 60);
  Make("fastrtps_0123456789abcde_el", 0, 60);

  const DeadSegments dead = RemoveDeadSegments(dir_);
  EXPECT_EQ(dead.removed, 1);
  EXPECT_GE(dead.bytes, 64u * 1024);
  EXPECT_FALSE(Exists("fastrtps_0123456789abcdef"));
  EXPECT_FALSE(Exists("fastrtps_0123456789abcdef_el"));
  EXPECT_TRUE(Exists("fastrtps_fedcba9876543210"));
  EXPECT_TRUE(Exists("fastrtps_fedcba9876543210_el"));
  EXPECT_TRUE(Exists("fastrtps_00000000000000aa"));
  EXPECT_TRUE(Exists("fastrtps_00000000000000aa_el"));
  EXPECT_TRUE(Exists("fastrtps_port7411"));
  EXPECT_TRUE(Exists("fastrtps_port7411_el"));
  EXPECT_TRUE(Exists("fast_datasharing_01.0f.78.fd.94.1e.65.a4.00.00.00.00_0.0.2.3"));
  EXPECT_TRUE(Exists("fastrtps_0123456789abcde"));

  // Its owner gone, the held one goes too.
  close(fd);
  EXPECT_EQ(RemoveDeadSegments(dir_).removed, 1);
  EXPECT_FALSE(Exists("fastrtps_fedcba9876543210"));
}

TEST_F(SharedMemoryTest, AMissingFolderHasNothingToRemoveAndNoRoom) {
  EXPECT_EQ(RemoveDeadSegments(dir_ + "/missing").removed, 0);
  EXPECT_EQ(SharedMemoryFree(dir_ + "/missing"), -1);
  EXPECT_GT(SharedMemoryFree(dir_), 0);
}

}  // namespace
}  // namespace tentacle::transport
