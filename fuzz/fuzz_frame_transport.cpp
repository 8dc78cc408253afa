// The camera-frame stream decoder (TWF1 header + pixels) on arbitrary bytes, fed in chunks whose sizes
// come from the input.
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/link/frame_transport.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace link = tidewatch::link;
  link::FrameDecoder decoder("fuzz");
  std::size_t pos = 0;
  try {
    while (pos < size) {
      const std::size_t chunk = 1 + data[pos] % 97;
      const std::size_t n = chunk < size - pos ? chunk : size - pos;
      decoder.feed(data + pos, n);
      pos += n;
      while (auto f = decoder.next()) {
        const int type = f->image.type();
        if (f->image.empty() || (type != CV_8UC3 && type != CV_8UC1)) std::abort();
      }
    }
  } catch (const link::LinkError&) {
  }
  if (decoder.pending_bytes() > size) std::abort();
  return 0;
}
