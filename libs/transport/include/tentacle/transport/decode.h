// A sample's serialized payload (as a DDS reader receives it, or as the recorder wrote it to an
// MCAP file) back into its generated type: the live dashboard, the recording player and the
// experiments read recordings with it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "tentacle/transport/msg_traits.h"

namespace tentacle::transport {

/// Decodes `size` bytes at `data` (the encapsulation header first) into `out`; false when they
/// are not a sample of T (too short, too long for any of our types, or refused by the decoder).
template <class T>
bool DecodePayload(const std::uint8_t* data, std::size_t size, T& out) {
  if (data == nullptr || size < 4 || size > (1u << 20)) return false;
  typename MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {  // fastcdr throws on a payload shorter than the type
    return false;
  }
}

}  // namespace tentacle::transport
