// The pipes between the benchmark's two processes: newline-terminated JSON, read with timeouts
// so that neither process can hang on the other.
#pragma once

#include <chrono>
#include <string>

#include "bench.h"

namespace tentacle::bench {

/// Writes `message` and a newline; false when the pipe is closed.
bool WriteLine(int fd, const json& message);

// A string field of a message, empty when absent or not a string. (json::value() with a string
// default trips GCC 12's -Wnull-dereference inside nlohmann's headers.)
std::string StringField(const json& message, const char* key);

class LineReader {
 public:
  enum class Status { kLine, kTimeout, kEof };

  explicit LineReader(int fd) : fd_(fd) {}

  Status Read(std::chrono::milliseconds timeout, std::string* line);

 private:
  int fd_;
  std::string buffer_;
  bool eof_ = false;
};

}  // namespace tentacle::bench
