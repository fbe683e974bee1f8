// The room Fast DDS's shared-memory transport takes in /dev/shm, and the segments it leaves there.
//
// Each participant with the shared-memory transport creates one segment (SharedMemTransport's
// segment_size plus its buffer descriptors: 4.6 MB here, participant.cc) and two ports, and the
// pages are taken when the segment is created. Fast DDS 2.9.1 removes them when the participant
// is deleted, but a process killed by a signal leaves its segment behind for good: 2.9.1 resets
// dead ports when it reuses them but never removes a dead segment. A tmpfs that runs out of room
// does not fail the write: the process that touches the page gets SIGBUS. On a container's
// default 64 MB /dev/shm, one rig (9 participants, 42 MB) and a few leftovers of killed processes
// crash the next one to start. So before a participant takes shared memory, RemoveDeadSegments
// frees the leftovers and SharedMemoryFree says whether the segment still fits.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace tentacle::transport {

/// Where Boost.Interprocess (and so Fast DDS) keeps shared memory on Linux.
inline constexpr const char* kSharedMemoryDir = "/dev/shm";

/// The room one participant's shared-memory transport takes: the segment (4 MiB of buffers and
/// 0.37 MB of descriptors), its two ports (0.2 MB each), the data-sharing pools of its writers,
/// and a margin.
inline constexpr std::uint64_t kSharedMemoryPerParticipant = 6ull << 20;

struct DeadSegments {
  int removed = 0;          ///< segments removed (with their lock files)
  std::uint64_t bytes = 0;  ///< the room they took
};

/// Removes from `dir` every Fast DDS segment ("fastrtps_" and 16 hex digits) whose lock file
/// ("…_el", which its participant holds locked as long as it lives) is not locked and is older
/// than `min_age` (a participant locks the file the moment it creates it; the age keeps clear of
/// that instant). Ports ("fastrtps_port…") are left alone: Fast DDS resets them itself, and a
/// live sender may still have one open. Errors (a file gone meanwhile, no permission) skip the
/// file.
DeadSegments RemoveDeadSegments(const std::string& dir = kSharedMemoryDir,
                                std::chrono::seconds min_age = std::chrono::seconds(2));

/// The bytes an unprivileged writer can still take in `dir` (statvfs); -1 when it cannot be
/// read (no such directory).
std::int64_t SharedMemoryFree(const std::string& dir = kSharedMemoryDir);

}  // namespace tentacle::transport
