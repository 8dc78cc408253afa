// Per-frame IMU attitude files on arbitrary text; the first byte picks one of the column layouts and units
// a user can configure, the rest is the file.
#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/io/imu.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kColumns[] = {"roll,pitch,yaw", "roll,pitch", "skip,roll,pitch", "_,pitch,roll,yaw"};
  tidewatch::io::ImuFormat format;
  format.columns = kColumns[data[0] % 4];
  format.units = (data[0] & 4) ? "rad" : "deg";
  try {
    const auto s = tidewatch::io::parse_imu_text(tidewatch::fuzz::as_string(data + 1, size - 1), format, "fuzz.txt");
    if (!std::isfinite(s.roll_rad) || !std::isfinite(s.pitch_rad) || !std::isfinite(s.yaw_rad)) std::abort();
    if (!tidewatch::io::down_in_camera(s).allFinite()) std::abort();
  } catch (const tidewatch::io::ImuError&) {
  }
  return 0;
}
