#pragma once
// Point-cloud files for LIDAR (and saved stereo) input.
//
// Readers (format from the extension, case-insensitive):
//   .pcd  PCL's format, DATA ascii or binary (binary_compressed is rejected with a clear message); any
//         field layout with x, y, z (types F 4/8, I/U 1/2/4, COUNT >= 1); "intensity" is kept if present.
//   .ply  format ascii 1.0 or binary_little_endian 1.0 (big endian rejected); the "vertex" element with
//         float/double/int properties x, y, z (and "intensity" if present); other elements, before or
//         after it, are skipped (list properties included).
//   .bin  KITTI velodyne: consecutive float32 records x, y, z, intensity (16 bytes each).
// Points with a NaN or infinite coordinate are dropped and counted (organised PCD clouds mark missing
// returns with NaN). A file shorter than its header says, or a .bin whose size is not a multiple of 16,
// is a PointCloudError naming the file and the expected and found sizes. Coordinates are returned as
// stored (see CloudAxes to convert a LIDAR's x-forward/y-left/z-up frame to the camera frame).
//
// Limits: memory is bounded by the file's size, never by what its header claims. Every count (PCD
// WIDTH, HEIGHT, POINTS, COUNT; PLY element counts) is checked, with overflow-checked arithmetic, against
// the bytes left after the header before anything is reserved: a binary record takes its declared bytes,
// an ascii number at least two (digit and separator). PCD WIDTH x HEIGHT must equal POINTS; COUNT must be
// >= 1; a PLY list holds fewer than 10^7 entries; a header has at most 10000 lines.
#include <stdexcept>
#include <string>

#include "tidewatch/core/point_cloud.hpp"

namespace tidewatch::io {

class PointCloudError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PointCloudReadStats {
  std::string format;          ///< "pcd-ascii", "pcd-binary", "ply-ascii", "ply-binary", "kitti-bin"
  long points_in_file = 0;     ///< as declared by the header (or size / 16)
  long dropped_nonfinite = 0;  ///< points with NaN/inf coordinates, not returned
};

/// Reads any supported file; throws PointCloudError (unknown extension, unreadable, malformed, truncated).
PointCloud read_point_cloud(const std::string& path, PointCloudReadStats* stats = nullptr);
PointCloud read_pcd(const std::string& path, PointCloudReadStats* stats = nullptr);
PointCloud read_ply(const std::string& path, PointCloudReadStats* stats = nullptr);
PointCloud read_kitti_bin(const std::string& path, PointCloudReadStats* stats = nullptr);

/// The same readers on the bytes of a file already in memory; `source` names it in messages.
PointCloud parse_pcd(const std::string& bytes, const std::string& source, PointCloudReadStats* stats = nullptr);
PointCloud parse_ply(const std::string& bytes, const std::string& source, PointCloudReadStats* stats = nullptr);
PointCloud parse_kitti_bin(const std::string& bytes, const std::string& source, PointCloudReadStats* stats = nullptr);

/// True for the extensions read_point_cloud accepts.
bool is_point_cloud_file(const std::string& path);

/// Writers (x, y, z float32, plus intensity when the cloud has it). Throw PointCloudError on I/O failure.
void write_ply(const std::string& path, const PointCloud& cloud, bool binary = true);
void write_pcd(const std::string& path, const PointCloud& cloud, bool binary = true);
void write_kitti_bin(const std::string& path, const PointCloud& cloud);

/// Axes of the stored coordinates.
enum class CloudAxes {
  kCamera,  ///< x right, y down, z forward (tidewatch's camera frame; stereo clouds)
  kFlu,     ///< x forward, y left, z up (KITTI velodyne, ROS REP 103 sensors)
};
/// Parses "camera" or "flu"; throws PointCloudError otherwise.
CloudAxes parse_cloud_axes(const std::string& text);
/// Converts in place to the camera frame (kFlu: camera = (-y, -z, x)).
void to_camera_axes(PointCloud& cloud, CloudAxes axes);

}  // namespace tidewatch::io
