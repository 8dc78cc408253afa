// MODD2 calibration.yaml (OpenCV FileStorage M1 D1 M2 D2 R T imageSize [R1 R2 P1 P2]) on arbitrary text.
#include "fuzz_input.hpp"
#include "tidewatch/io/stereo_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto c = tidewatch::io::parse_stereo_calibration(tidewatch::fuzz::as_string(data, size), "fuzz.yaml");
    (void)c.baseline_m();
    (void)c.is_ideal();
  } catch (const tidewatch::io::CalibrationError&) {
  }
  return 0;
}
