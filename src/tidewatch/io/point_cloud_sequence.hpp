#pragma once
// A directory of point clouds as a sequence, with optional per-frame IMU attitude:
//   DIR/<name>.pcd | .ply | .bin     the clouds (sorted by file name; DIR/clouds/ is used if it exists)
//   DIR/imu/<name>.txt               optional attitude for the cloud <name> (io/imu.hpp format)
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/point_cloud_io.hpp"

namespace tidewatch::io {

struct PointCloudSequenceOptions {
  CloudAxes axes = CloudAxes::kCamera;  ///< axes of the stored coordinates
  ImuFormat imu;
};

struct PointCloudFrame {
  int index = -1;                ///< position in the sequence
  std::string name;              ///< file stem
  PointCloud cloud;     ///< camera axes
  PointCloudReadStats stats;
  std::optional<ImuSample> imu;  ///< empty when there is no IMU file for this cloud or it is unreadable
  std::string imu_error;         ///< why `imu` is empty
  bool imu_unreadable = false;   ///< the IMU file exists but could not be read or parsed (imu_error says why)
};

class PointCloudSequence {
 public:
  /// Throws PointCloudError when DIR does not exist or holds no cloud files.
  static PointCloudSequence open(const std::string& dir, const PointCloudSequenceOptions& options = {});
  /// True when `dir` holds at least one cloud file (directly or in clouds/).
  static bool looks_like(const std::string& dir);

  int size() const { return static_cast<int>(files_.size()); }
  /// Reads cloud i; throws PointCloudError for unreadable/truncated files.
  PointCloudFrame read(int i) const;
  const std::string& path(int i) const { return files_.at(static_cast<std::size_t>(i)); }
  bool has_imu_directory() const { return !imu_dir_.empty(); }

 private:
  std::vector<std::string> files_;
  std::string imu_dir_;
  PointCloudSequenceOptions options_;
};

}  // namespace tidewatch::io
