// Activation <-> its plain struct: control writes it, the session and the monitor views read it.
#pragma once

#include <array>
#include <cstddef>

#include "controlPubSubTypes.h"
#include "tentacle/control/velocity_law.h"

namespace tentacle::translate {

struct Activation {
  static constexpr std::size_t kMaxChannels = 16;  ///< the IDL bound
  std::size_t channel_count = 0;                   ///< at most kMaxChannels
  std::array<float, kMaxChannels> activation{};    ///< per channel, [0, 1]
  float threshold = 0.0F;
  bool intention = false;
  control::Direction direction = control::Direction::kNone;
  bool calibrated = false;
};

/// Fills every field of `out` but the header; a count beyond kMaxChannels is cut to it.
void ToMsg(const Activation& activation, msg::Activation& out);
/// A count beyond kMaxChannels (a malformed sample) is cut to it.
Activation FromMsg(const msg::Activation& activation);

}  // namespace tentacle::translate
