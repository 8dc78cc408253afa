#include "tidewatch/io/point_cloud_sequence.hpp"

#include <algorithm>
#include <filesystem>

namespace tidewatch::io {
namespace fs = std::filesystem;

namespace {
std::string cloud_dir(const std::string& dir) {
  std::error_code ec;
  const fs::path sub = fs::path(dir) / "clouds";
  return fs::is_directory(sub, ec) ? sub.string() : dir;
}

std::vector<std::string> list_clouds(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec) && is_point_cloud_file(e.path().string())) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

bool PointCloudSequence::looks_like(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  return !list_clouds(cloud_dir(dir)).empty();
}

PointCloudSequence PointCloudSequence::open(const std::string& dir, const PointCloudSequenceOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw PointCloudError(dir + ": not a directory");
  PointCloudSequence seq;
  seq.options_ = options;
  seq.files_ = list_clouds(cloud_dir(dir));
  if (seq.files_.empty()) throw PointCloudError(dir + ": no .pcd, .ply or .bin files");
  const fs::path imu = fs::path(dir) / "imu";
  if (fs::is_directory(imu, ec)) seq.imu_dir_ = imu.string();
  return seq;
}

PointCloudFrame PointCloudSequence::read(int i) const {
  if (i < 0 || i >= size()) throw PointCloudError("point-cloud sequence: frame " + std::to_string(i) + " out of range");
  PointCloudFrame f;
  f.index = i;
  const std::string& p = files_[static_cast<std::size_t>(i)];
  f.name = fs::path(p).stem().string();
  f.cloud = read_point_cloud(p, &f.stats);
  to_camera_axes(f.cloud, options_.axes);
  if (imu_dir_.empty()) {
    f.imu_error = "no imu/ directory";
  } else {
    const std::string imu_path = (fs::path(imu_dir_) / (f.name + ".txt")).string();
    std::error_code ec;
    if (!fs::exists(imu_path, ec)) {
      f.imu_error = imu_path + ": missing";
    } else {
      try {
        f.imu = read_imu_file(imu_path, options_.imu);
      } catch (const ImuError& e) {
        f.imu_error = e.what();
        f.imu_unreadable = true;
      }
    }
  }
  return f;
}

}  // namespace tidewatch::io
