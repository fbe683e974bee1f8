// Dead Fast DDS segments and the room left in /dev/shm (shared_memory.h says why).
#include "tentacle/transport/shared_memory.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cctype>
#include <ctime>
#include <string_view>
#include <vector>

namespace tentacle::transport {

namespace {

// "fastrtps_" + 16 hex digits + "_el": the lock file of a segment (SharedMemManager names a
// segment after its domain name, "fastrtps", and a random 8-byte id).
bool IsSegmentLock(std::string_view name, std::string_view* segment) {
  constexpr std::string_view kPrefix = "fastrtps_", kSuffix = "_el";
  if (name.size() != kPrefix.size() + 16 + kSuffix.size()) return false;
  if (name.substr(0, kPrefix.size()) != kPrefix) return false;
  if (name.substr(name.size() - kSuffix.size()) != kSuffix) return false;
  for (char c : name.substr(kPrefix.size(), 16)) {
    if (std::isxdigit(static_cast<unsigned char>(c)) == 0) return false;
  }
  *segment = name.substr(0, name.size() - kSuffix.size());
  return true;
}

}  // namespace

DeadSegments RemoveDeadSegments(const std::string& dir, std::chrono::seconds min_age) {
  DeadSegments dead;
  DIR* listing = opendir(dir.c_str());
  if (listing == nullptr) return dead;
  std::vector<std::string> locks;
  while (const dirent* entry = readdir(listing)) {
    std::string_view segment;
    if (IsSegmentLock(entry->d_name, &segment)) locks.emplace_back(entry->d_name);
  }
  closedir(listing);

  const std::time_t now = std::time(nullptr);
  for (const std::string& lock_name : locks) {
    const std::string lock_path = dir + "/" + lock_name;
    const std::string segment_path = lock_path.substr(0, lock_path.size() - 3);
    struct stat lock_stat {};
    if (stat(lock_path.c_str(), &lock_stat) != 0) continue;
    if (now - lock_stat.st_mtime < min_age.count()) continue;
    const int fd = open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    // A live participant holds this lock; getting it means its owner is gone.
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      struct stat segment_stat {};
      if (stat(segment_path.c_str(), &segment_stat) == 0 && unlink(segment_path.c_str()) == 0) {
        ++dead.removed;
        dead.bytes += static_cast<std::uint64_t>(segment_stat.st_blocks) * 512u;
      }
      unlink(lock_path.c_str());
      flock(fd, LOCK_UN);
    }
    close(fd);
  }
  return dead;
}

std::int64_t SharedMemoryFree(const std::string& dir) {
  struct statvfs fs {};
  if (statvfs(dir.c_str(), &fs) != 0) return -1;
  return static_cast<std::int64_t>(fs.f_bavail) * static_cast<std::int64_t>(fs.f_frsize);
}

}  // namespace tentacle::transport
