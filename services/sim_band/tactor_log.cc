// CSV rows of tactor events.
#include "tactor_log.h"

#include <time.h>

#include <cerrno>
#include <cstring>

namespace tentacle::sim_band {

TactorLog::~TactorLog() {
  if (file_ != nullptr) std::fclose(file_);
}

std::string TactorLog::Open(const std::string& path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) return "cannot create " + path + ": " + std::strerror(errno);
  std::fputs("t_s,tactor,event,intensity,cause\n", file_);
  std::fflush(file_);
  return {};
}

int TactorLog::Update(const std::uint8_t* before, const std::uint8_t* after, std::size_t tactors,
                      const char* cause) {
  if (file_ == nullptr) return 0;
  int rows = 0;
  std::string time;  // one timestamp for every tactor a command changed
  for (std::size_t k = 0; k < tactors; ++k) {
    if (before[k] == after[k]) continue;
    if (time.empty()) time = RealtimeSeconds();
    const char* event = before[k] == 0 ? "on" : (after[k] == 0 ? "off" : "change");
    std::fprintf(file_, "%s,%zu,%s,%u,%s\n", time.c_str(), k + 1, event,
                 static_cast<unsigned>(after[k]), cause);
    std::fflush(file_);
    ++rows;
  }
  return rows;
}

std::string RealtimeSeconds() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  char text[32];
  std::snprintf(text, sizeof(text), "%lld.%06ld", static_cast<long long>(now.tv_sec),
                now.tv_nsec / 1000);
  return text;
}

}  // namespace tentacle::sim_band
