#include "tidewatch/surface/detector.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <random>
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
  // The reprojection applied the range limits already.
  detect_from_cloud(stereo.cloud.points, false, imu, result);
  return result;
}

DetectionResult SurfaceDetector::detect_cloud(const PointCloud& cloud, const std::optional<ImuAttitude>& imu) {
  DetectionResult result;
  // 2: Cloud (given); the range limits are applied inside the plane sampling and the above-surface pass.
  result.input_points = static_cast<long>(cloud.size());
  detect_from_cloud(cloud.points, true, imu, result);
  return result;
}

void SurfaceDetector::detect_from_cloud(const std::vector<Point3f>& cloud, bool apply_range,
                                        const std::optional<ImuAttitude>& imu, DetectionResult& result) {
  const auto rmin2 = static_cast<float>(config_.range.min_range_m * config_.range.min_range_m);
  const auto rmax2 = static_cast<float>(config_.range.max_range_m * config_.range.max_range_m);
  auto in_range = [&](const Point3f& p) {
    if (!apply_range) return true;
    const float r2 = p.squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2;
  };
  // The points RANSAC scores: up to plane.sample_points in-range points drawn with the plane seed (the
  // whole cloud is never copied).
  auto t0 = Clock::now();
  plane_sample_.clear();
  const auto n_sample = static_cast<std::size_t>(config_.plane.sample_points);
  if (cloud.size() <= n_sample) {
    for (const auto& p : cloud)
      if (in_range(p)) plane_sample_.push_back(p);
  } else {
    std::mt19937 rng(static_cast<std::uint32_t>(config_.plane.seed) ^ 0x9e3779b9u);
    std::uniform_int_distribution<std::size_t> pick(0, cloud.size() - 1);
    for (std::size_t tries = 0; tries < 20 * n_sample && plane_sample_.size() < n_sample; ++tries) {
      const Point3f& p = cloud[pick(rng)];
      if (in_range(p)) plane_sample_.push_back(p);
    }
  }
  result.times.range_ms = ms_since(t0);

  // 3-6: SeaSurface <- PlaneFit(Cloud) (RANSAC, IMU-constrained); if not OK, SeaSurface <- IMUFit(IMU).
  t0 = Clock::now();
  std::optional<Eigen::Vector3d> normal;
  result.imu_available = imu.has_value() && config_.imu.use_imu;
  if (result.imu_available) normal = imu_normal(*imu);
  result.plane =
      fit_water_plane(plane_sample_, normal, config_.plane, imu_water_normal(ImuAttitude{}, config_.imu.mount));
  result.frame = make_plane_frame(result.plane.plane);
  result.times.plane_ms = ms_since(t0);

  // 7: AboveSurface <- Cloud(height > epsilon), within the range limits.
  t0 = Clock::now();
  {
    const Eigen::Vector3f n = result.plane.normal().cast<float>();
    const float d = static_cast<float>(result.plane.offset());
    const float eps = static_cast<float>(config_.above.epsilon_m);
    above_buffer_.clear();
    support_sample_.clear();
    const bool support = config_.objects.max_see_through < 1.0;
    // Every stride-th point (about kSupportSamples in all) for the support test, in the plane frame.
    constexpr std::size_t kSupportSamples = 60000;
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kSupportSamples);
    const Eigen::Matrix3f rot = result.frame.rotation.cast<float>();
    const Eigen::Vector3f origin = result.frame.origin.cast<float>();
    long kept = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Point3f& p = cloud[i];
      if (!in_range(p)) continue;
      ++kept;
      if (n.dot(p) + d > eps) above_buffer_.push_back(p);
      if (support && i % stride == 0) {
        const Eigen::Vector3f q = rot * (p - origin);
        if (q.y() > 0.05f) support_sample_.push_back(q);
      }
    }
    result.cloud_points = kept;
    result.above_water.points.assign(above_buffer_.begin(), above_buffer_.end());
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
  {
    // The support-test sample grouped by bearing (a counting sort into bins of lateral / forward), so
    // that each component reads only its wedge.
    SupportInput& support = support_;
    constexpr std::size_t kBins = 256;
    float tmin = std::numeric_limits<float>::infinity(), tmax = -tmin;
    for (const auto& q : support_sample_) {
      const float t = q.x() / q.y();
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    support.bin_start.assign(kBins + 1, 0);
    binned_support_.resize(support_sample_.size());
    if (!support_sample_.empty()) {
      support.tangent_min = tmin;
      support.bin_width = std::max(1e-6f, (tmax - tmin) / static_cast<float>(kBins)) * 1.0001f;
      const auto bin_of = [&](const Eigen::Vector3f& q) {
        return std::min<std::size_t>(kBins - 1, static_cast<std::size_t>((q.x() / q.y() - tmin) / support.bin_width));
      };
      for (const auto& q : support_sample_) ++support.bin_start[bin_of(q) + 1];
      for (std::size_t b = 0; b < kBins; ++b) support.bin_start[b + 1] += support.bin_start[b];
      std::vector<std::uint32_t> fill(support.bin_start.begin(), support.bin_start.end() - 1);
      for (const auto& q : support_sample_) binned_support_[fill[bin_of(q)]++] = q;
    }
    support.plane_points = &binned_support_;
    support.camera_height_m = result.plane.offset();
    support.depth_spread_per_m2 = density_options_.disparity_noise_px /
                                  std::max(1e-9, density_options_.focal_px * density_options_.baseline_m);
    ObstacleResult objects = extract_obstacles(result.above_water.points, grid_, density_, result.frame,
                                               config_.objects, &labels_, &support);
    result.rejected_floating = objects.rejected_floating;
    result.rejected_see_through = objects.rejected_see_through;
    result.obstacles = std::move(objects.obstacles);
  }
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
