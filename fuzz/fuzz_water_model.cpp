// The superpixel baseline's water model file (OpenCV FileStorage YAML) on arbitrary text.
#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/baseline/water_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto m = tidewatch::baseline::parse_model(tidewatch::fuzz::as_string(data, size), "fuzz.yaml");
    if (m.prototypes.empty() || !std::isfinite(m.nearest_ssd(cv::Vec3d(50, 0, 0)))) std::abort();
  } catch (const tidewatch::baseline::ModelError&) {
  }
  return 0;
}
