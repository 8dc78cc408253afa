// The MAVLink 2 stream parser on arbitrary bytes, fed in chunks whose sizes come from the input. Every
// frame it returns must carry a known message with a payload no longer than 255 bytes.
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/link/mavlink.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace link = tidewatch::link;
  link::FrameParser parser;
  std::size_t pos = 0, frames = 0;
  while (pos < size) {
    const std::size_t chunk = 1 + data[pos] % 64;
    const std::size_t n = chunk < size - pos ? chunk : size - pos;
    for (const link::Frame& f : parser.push(data + pos, n)) {
      ++frames;
      if (link::find_message_spec(f.msgid) == nullptr || f.payload.size() > link::kMavlinkMaxPayloadBytes) std::abort();
      (void)link::decode<link::Heartbeat>(f);
      (void)link::decode<link::ManualControl>(f);
      (void)link::decode<link::RcChannelsOverride>(f);
    }
    pos += n;
  }
  if (parser.stats().frames_ok != frames) std::abort();
  if (parser.pending_bytes() > link::kMavlinkHeaderBytes + link::kMavlinkMaxPayloadBytes + link::kMavlinkChecksumBytes) {
    std::abort();
  }
  return 0;
}
