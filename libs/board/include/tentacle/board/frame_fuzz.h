// The frame decoder's fuzz property, shared by the libFuzzer target (fuzz/, Clang builds) and a
// unit test that replays a seeded corpus through it in every build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace tentacle::board {

/// Decodes `data[1..]` twice, once fed in chunks whose sizes follow from `data[0]`, once whole,
/// and checks what must hold for any input: every frame handed out is valid and occurs byte for
/// byte in the input, both passes give the same frames, the byte accounting balances, Feed and
/// Next never stall, and Flush empties the buffer. Returns "" or the property that failed.
std::string CheckFrameDecoder(const std::uint8_t* data, std::size_t size);

}  // namespace tentacle::board
