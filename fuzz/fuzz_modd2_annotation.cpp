// MODD2 per-frame annotations (.mat, struct `annotations` with obstacles and sea_edge). matio reads from a
// path, so each input is written to a scratch file first.
#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/io/modd2_annotations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = tidewatch::fuzz::write_scratch(data, size, ".mat");
  try {
    const auto a = tidewatch::io::read_modd2_annotation(path);
    for (const auto& b : a.obstacles_px) {
      if (!(b.width >= 0 && b.height >= 0) || !std::isfinite(b.x) || !std::isfinite(b.y)) std::abort();
    }
  } catch (const tidewatch::io::AnnotationError&) {
  }
  return 0;
}
