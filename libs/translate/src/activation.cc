// Activation translator (activation.h).
#include "tentacle/translate/activation.h"

#include <algorithm>

#include "tentacle/translate/velocity_command.h"

namespace tentacle::translate {

void ToMsg(const Activation& a, msg::Activation& out) {
  const std::size_t count = std::min(a.channel_count, Activation::kMaxChannels);
  out.channel_count(static_cast<std::uint8_t>(count));
  for (std::size_t i = 0; i < count; ++i) out.activation()[i] = a.activation[i];
  out.threshold(a.threshold);
  out.intention(a.intention);
  out.direction(ToMsg(a.direction));
  out.calibrated(a.calibrated);
}

Activation FromMsg(const msg::Activation& a) {
  Activation out;
  out.channel_count = std::min<std::size_t>(a.channel_count(), Activation::kMaxChannels);
  for (std::size_t i = 0; i < out.channel_count; ++i) out.activation[i] = a.activation()[i];
  out.threshold = a.threshold();
  out.intention = a.intention();
  out.direction = FromMsg(a.direction());
  out.calibrated = a.calibrated();
  return out;
}

}  // namespace tentacle::translate
