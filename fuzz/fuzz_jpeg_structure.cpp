// The JPEG completeness check (marker segments and scans up to EOI) that decides whether a frame is
// decoded at all, on arbitrary bytes.
#include "fuzz_input.hpp"
#include "tidewatch/io/image_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tidewatch::io::incomplete_jpeg_reason(tidewatch::fuzz::as_string(data, size));
  return 0;
}
