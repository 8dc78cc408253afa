// The point-cloud readers (PCD ascii/binary, PLY ascii/binary, KITTI .bin) on arbitrary bytes: each input
// goes to all three parsers, which must either return finite points or throw PointCloudError.
#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "tidewatch/io/point_cloud_io.hpp"

namespace {

void check(const tidewatch::PointCloud& cloud, const tidewatch::io::PointCloudReadStats& stats) {
  if (cloud.has_intensity() == false && !cloud.intensity.empty()) std::abort();
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) std::abort();  // the readers drop non-finite points
  }
  if (stats.points_in_file < static_cast<long>(cloud.size())) std::abort();
}

template <class Parse>
void run(Parse parse, const std::string& bytes) {
  try {
    tidewatch::io::PointCloudReadStats stats;
    check(parse(bytes, "fuzz", &stats), stats);
  } catch (const tidewatch::io::PointCloudError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = tidewatch::fuzz::as_string(data, size);
  run(tidewatch::io::parse_pcd, bytes);
  run(tidewatch::io::parse_ply, bytes);
  run(tidewatch::io::parse_kitti_bin, bytes);
  return 0;
}
