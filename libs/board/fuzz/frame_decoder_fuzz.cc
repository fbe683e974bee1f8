// libFuzzer entry point of the frame decoder (built only with Clang, TENTACLE_BOARD_FUZZ):
//   board_frame_fuzz -max_total_time=30 corpus/
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tentacle/board/frame_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string error = tentacle::board::CheckFrameDecoder(data, size);
  if (!error.empty()) {
    std::fprintf(stderr, "frame decoder property violated: %s\n", error.c_str());
    std::abort();
  }
  return 0;
}
