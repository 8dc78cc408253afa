#include "tidewatch/surface/detector.hpp"

#include <chrono>
#include <stdexcept>

namespace tidewatch::surface {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

SurfaceDetector::SurfaceDetector(const SurfaceConfig& config, std::optional<StereoGeometry> geometry)
    : config_(config), geometry_(std::move(geometry)) {
  config_.validate();
  density_options_ = config_.density_options();
  if (geometry_) {
    if (config_.density_from_calibration) {
      if (geometry_->focal_px() > 0) density_options_.focal_px = geometry_->focal_px();
      if (geometry_->baseline_m() > 0) density_options_.baseline_m = geometry_->baseline_m();
    }
    stereo_.emplace(config_.stereo_options(), *geometry_);
  }
}

Eigen::Vector3d SurfaceDetector::imu_normal(const ImuAttitude& imu) const {
  return imu_water_normal(imu, config_.imu.mount);
}

DetectionResult SurfaceDetector::detect_stereo(const cv::Mat& left, const cv::Mat& right,
                                               const std::optional<ImuAttitude>& imu) {
  if (!stereo_) throw std::logic_error("SurfaceDetector::detect_stereo: constructed without a stereo geometry");
  DetectionResult result;
  // 2: Cloud <- Stereo(ImagePair): rectify, block matching, reprojection with Q, range limits.
  StereoCloudResult stereo = stereo_->compute(left, right);
  result.times.rectify_ms = stereo.rectify_ms;
  result.times.stereo_ms = stereo.match_ms;
  result.times.reproject_ms = stereo.reproject_ms;
  result.input_points = stereo.valid_disparities;
  result.cloud_points = static_cast<long>(stereo.cloud.size());
  detect_from_cloud(stereo.cloud.points, imu, result);
  return result;
}

DetectionResult SurfaceDetector::detect_cloud(const PointCloud& cloud, const std::optional<ImuAttitude>& imu) {
  DetectionResult result;
  // 2: Cloud (given), restricted to the range limits.
  auto t0 = Clock::now();
  const double rmin2 = config_.range.min_range_m * config_.range.min_range_m;
  const double rmax2 = config_.range.max_range_m * config_.range.max_range_m;
  std::vector<Point3f> in_range;
  in_range.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    const double r2 = p.squaredNorm();
    if (r2 >= rmin2 && r2 <= rmax2) in_range.push_back(p);
  }
  result.input_points = static_cast<long>(cloud.size());
  result.cloud_points = static_cast<long>(in_range.size());
  result.times.range_ms = ms_since(t0);
  detect_from_cloud(in_range, imu, result);
  return result;
}

void SurfaceDetector::detect_from_cloud(const std::vector<Point3f>& cloud, const std::optional<ImuAttitude>& imu,
                                        DetectionResult& result) {
  // 3-6: SeaSurface <- PlaneFit(Cloud) (RANSAC, IMU-constrained); if not OK, SeaSurface <- IMUFit(IMU).
  auto t0 = Clock::now();
  std::optional<Eigen::Vector3d> normal;
  result.imu_available = imu.has_value() && config_.imu.use_imu;
  if (result.imu_available) normal = imu_normal(*imu);
  result.plane = fit_water_plane(cloud, normal, config_.plane, imu_water_normal(ImuAttitude{}, config_.imu.mount));
  result.frame = make_plane_frame(result.plane.plane);
  result.times.plane_ms = ms_since(t0);

  // 7: AboveSurface <- Cloud(height > epsilon).
  t0 = Clock::now();
  {
    const Eigen::Vector3f n = result.plane.normal().cast<float>();
    const float d = static_cast<float>(result.plane.offset());
    const float eps = static_cast<float>(config_.above.epsilon_m);
    auto& above = result.above_water.points;
    above.clear();
    for (const auto& p : cloud) {
      if (n.dot(p) + d > eps) above.push_back(p);
    }
  }
  result.times.above_ms = ms_since(t0);

  // 8-9: PointDensity <- PDEstimation(AboveSurface) (voxels + 3D box filter); 3Dblobs <- Threshold.
  t0 = Clock::now();
  voxelise(result.above_water.points, result.frame, density_options_, grid_);
  threshold_density(grid_, result.frame, density_options_, 1.0, density_, tmp_);
  result.grid_dims = grid_.dims;
  result.marked_voxels = density_.marked_cells;
  result.times.density_ms = ms_since(t0);

  // 10-11: Objects <- FloodFill(3Dblobs); Obstacles <- MeanMinMax(Objects).
  t0 = Clock::now();
  result.obstacles = extract_obstacles(result.above_water.points, grid_, density_, result.frame, config_.objects).obstacles;
  result.times.objects_ms = ms_since(t0);

  // Section 4: cuboids -> image boxes, too-small and overlapping boxes filtered.
  t0 = Clock::now();
  if (geometry_) {
    result.boxes = project_obstacles(result.obstacles, result.frame, geometry_->p1, geometry_->image_size.width,
                                     geometry_->image_size.height, config_.boxes);
  }
  result.times.boxes_ms = ms_since(t0);
}

}  // namespace tidewatch::surface
