#include "tidewatch/surface/detector.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "tidewatch/core/cpu_dispatch.hpp"

namespace tidewatch::surface {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct AboveTest {
  float nx, ny, nz, d, eps;  // plane n . p + d, height threshold epsilon
  float lo2, hi2;            // squared range limits
  float thin2;               // squared thinning range Z0^2 (thinning_keeps); 0 = off
};

// Per point of xyz (n packed x, y, z floats, the first of them point `first` of the cloud): bit 0 = in
// range, bit 1 = in range, above epsilon and kept by the thinning (density_grid.hpp). Returns the number
// in range. Branch-free so that it vectorises; built for SSE2 and AVX2.
TIDEWATCH_CLONE_AVX2
int mark_above_surface(const float* xyz, std::size_t n, std::uint32_t first, AboveTest t, std::uint8_t* marked) {
  int in_range = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const float x = xyz[3 * j], y = xyz[3 * j + 1], z = xyz[3 * j + 2];
    const float r2 = x * x + y * y + z * z;
    const int ok = static_cast<int>(r2 >= t.lo2) & static_cast<int>(r2 <= t.hi2);
    const int up = static_cast<int>(t.nx * x + t.ny * y + t.nz * z + t.d > t.eps) &
                   static_cast<int>(thinning_keeps(first + static_cast<std::uint32_t>(j), r2, t.thin2));
    in_range += ok;
    marked[j] = static_cast<std::uint8_t>(ok | ((ok & up) << 1));
  }
  return in_range;
}

}  // namespace

SurfaceDetector::SurfaceDetector(const SurfaceConfig& config, std::optional<StereoGeometry> geometry)
    : config_(config), geometry_(std::move(geometry)) {
  config_.validate();
  density_options_ = config_.density_options();
  if (geometry_ && config_.density_from_calibration) {
    if (geometry_->focal_px() > 0) density_options_.focal_px = geometry_->focal_px();
    if (geometry_->baseline_m() > 0) density_options_.baseline_m = geometry_->baseline_m();
  }
  // Step 7 thins the points above and the density threshold is told so (density_grid.hpp).
  density_options_.thin_within_m = thinning_range_m(density_options_, config_.above.thin_face_points);
  // Epsilon's ramp follows the water's height noise, Z h sigma_d / (f b): a pair with half the f b
  // reaches a given noise at half the range.
  epsilon_range_m_ = config_.above.epsilon_range_m;
  const double fb_reference = config_.above.epsilon_range_focal_baseline_px_m;
  if (geometry_ && fb_reference > 0.0 && geometry_->focal_px() > 0.0 && geometry_->baseline_m() > 0.0) {
    epsilon_range_m_ *= geometry_->focal_px() * geometry_->baseline_m() / fb_reference;
  }
  if (geometry_) stereo_.emplace(config_.stereo_options(), *geometry_);
}

Eigen::Vector3d SurfaceDetector::imu_normal(const ImuAttitude& imu) const {
  return imu_water_normal(imu, config_.imu.mount);
}

DetectionResult SurfaceDetector::detect_stereo(const cv::Mat& left, const cv::Mat& right,
                                               const std::optional<ImuAttitude>& imu) {
  if (!stereo_) throw std::logic_error("SurfaceDetector::detect_stereo: constructed without a stereo geometry");
  // 2: Cloud <- Stereo(ImagePair): rectify, block matching, reprojection with Q, range limits.
  return detect_stereo_result(stereo_->compute(left, right), imu, left);
}

DetectionResult SurfaceDetector::detect_stereo_result(const StereoCloudResult& stereo,
                                                      const std::optional<ImuAttitude>& imu, const cv::Mat& left) {
  if (!stereo_) throw std::logic_error("SurfaceDetector::detect_stereo_result: constructed without a stereo geometry");
  if (stereo.disparity.size() != geometry_->image_size) {
    throw std::invalid_argument("SurfaceDetector::detect_stereo_result: disparity image is not of the calibration size");
  }
  if (!left.empty() && left.size() != geometry_->image_size) {
    throw std::invalid_argument("SurfaceDetector::detect_stereo_result: left image is " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + " but the calibration is for " +
                                std::to_string(geometry_->image_size.width) + "x" +
                                std::to_string(geometry_->image_size.height));
  }
  DetectionResult result;
  result.times.rectify_ms = stereo.rectify_ms;
  result.times.stereo_ms = stereo.match_ms;
  result.times.reproject_ms = stereo.reproject_ms;
  result.input_points = stereo.valid_disparities;
  // The reprojection applied the range limits already.
  detect_from_cloud(stereo.cloud.points, false, imu, &stereo.disparity, left.empty() ? nullptr : &left, result);
  return result;
}

DetectionResult SurfaceDetector::detect_cloud(const PointCloud& cloud, const std::optional<ImuAttitude>& imu) {
  DetectionResult result;
  // 2: Cloud (given); the range limits are applied inside the plane sampling and the above-surface pass.
  result.input_points = static_cast<long>(cloud.size());
  detect_from_cloud(cloud.points, true, imu, nullptr, nullptr, result);
  return result;
}

void SurfaceDetector::detect_from_cloud(const std::vector<Point3f>& cloud, bool apply_range,
                                        const std::optional<ImuAttitude>& imu, const cv::Mat* disparity16,
                                        const cv::Mat* left, DetectionResult& result) {
  const auto rmin2 = static_cast<float>(config_.range.min_range_m * config_.range.min_range_m);
  const auto rmax2 = static_cast<float>(config_.range.max_range_m * config_.range.max_range_m);
  auto in_range = [&](const Point3f& p) {
    if (!apply_range) return true;
    const float r2 = p.squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2;
  };
  // The points RANSAC scores: about plane.sample_points in-range points, every step-th point from a
  // start drawn with the plane seed. A strided subset is spread evenly over the cloud (a stereo cloud
  // is in pixel order: evenly over the image) and is read in memory order, where random picks from a
  // million points cost a cache miss each. When part of the cloud is out of range, a second pass with
  // the step shortened by the in-range share keeps about sample_points. The whole cloud is never copied.
  auto t0 = Clock::now();
  plane_sample_.clear();
  const auto n_sample = static_cast<std::size_t>(config_.plane.sample_points);
  if (cloud.size() <= n_sample) {
    for (const auto& p : cloud)
      if (in_range(p)) plane_sample_.push_back(p);
  } else {
    std::mt19937 rng(static_cast<std::uint32_t>(config_.plane.seed) ^ 0x9e3779b9u);
    std::size_t step = cloud.size() / n_sample;
    for (int pass = 0; pass < 2; ++pass) {
      plane_sample_.clear();
      const std::size_t start = std::uniform_int_distribution<std::size_t>(0, step - 1)(rng);
      std::size_t visited = 0;
      for (std::size_t i = start; i < cloud.size(); i += step, ++visited) {
        if (in_range(cloud[i])) plane_sample_.push_back(cloud[i]);
      }
      if (step == 1 || plane_sample_.size() >= n_sample * 9 / 10) break;
      const double share = static_cast<double>(plane_sample_.size()) / static_cast<double>(std::max<std::size_t>(1, visited));
      step = std::max<std::size_t>(1, static_cast<std::size_t>(static_cast<double>(step) * std::max(share, 0.05)));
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

  // 7: AboveSurface <- Cloud(height > epsilon), within the range limits. Where epsilon falls towards the
  // camera (above.near_epsilon_m), this cut is at the least epsilon and the voxelisation cuts again at
  // epsilon(forward). Not in the paper: near points are thinned here (above.thin_face_points,
  // density_grid.hpp): on the benchmark's reflections frames, a boat 4-8 m away brings 121 000 points
  // above the water, of which about 33 000 are kept.
  t0 = Clock::now();
  const AboveSurfaceOptions& above_options = config_.above;
  const bool one_epsilon = !(above_options.near_epsilon_m < above_options.epsilon_m);
  {
    const Eigen::Vector3f n = result.plane.normal().cast<float>();
    const float d = static_cast<float>(result.plane.offset());
    const float eps = static_cast<float>(above_options.near_epsilon_m);  // at most epsilon_m (validate())
    // The points above go straight into the result, with room for as many as last frame's (no growth
    // copies when the scene changes little); the level's cut compacts them in place (voxelise_above).
    std::vector<Point3f>& above = result.above_water.points;
    above.clear();
    above.reserve(above_capacity_hint_);
    // Every stride-th point (about objects.support_sample_points in all) for the support test and the local water level,
    // in the plane frame: those in range and ahead. Room for all of them up front, written by index without
    // a branch, cut to size after the pass.
    const bool support = config_.objects.max_see_through < 1.0 || config_.level.enabled;
    const auto support_samples = static_cast<std::size_t>(config_.objects.support_sample_points);
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / support_samples);
    support_sample_.resize(support ? (cloud.size() + stride - 1) / stride + 1 : 0);
    std::size_t n_support = 0;
    const Eigen::Matrix3f rot = result.frame.rotation.cast<float>();
    const Eigen::Vector3f origin = result.frame.origin.cast<float>();
    // Blocks of points: a branch-free pass the compiler vectorises marks the in-range points (bit 0) and
    // those of them above the surface (bit 1) and counts the in-range ones; a second pass copies the
    // points above, skipping 8 unmarked at a time. Same tests, same order as a plain loop over the points.
    static_assert(sizeof(Point3f) == 3 * sizeof(float), "Point3f must be three packed floats");
    constexpr std::size_t kBlock = 4096;
    std::array<std::uint8_t, kBlock> marked{};
    const float nx = n.x(), ny = n.y(), nz = n.z();
    // Without range limits every (finite) point passes the two comparisons.
    const float lo2 = apply_range ? rmin2 : -1.0f;
    const float hi2 = apply_range ? rmax2 : std::numeric_limits<float>::infinity();
    const auto thin = static_cast<float>(density_options_.thin_within_m);
    const AboveTest test{nx, ny, nz, d, eps, lo2, hi2, thin * thin};
    long kept = 0;
    std::size_t next_support = 0;  // the support sample: points 0, stride, 2 stride, ... that are in range
    for (std::size_t b0 = 0; b0 < cloud.size(); b0 += kBlock) {
      const std::size_t nb = std::min(kBlock, cloud.size() - b0);
      kept += mark_above_surface(cloud[b0].data(), nb, static_cast<std::uint32_t>(b0), test, marked.data());
      // Each point is written to the next free slot, which advances when the point is marked (no branch
      // on the mark: with the thinning, marks alternate within a surface). Room for the whole block is
      // made first; Point3f's default constructor leaves it unwritten, so this costs no fill.
      const std::size_t n_before = above.size();
      above.resize(n_before + nb);
      Point3f* const block_above = above.data() + n_before;
      std::size_t n_block = 0;
      for (std::size_t j = 0; j < nb;) {
        if (j + 8 <= nb) {
          std::uint64_t word;
          std::memcpy(&word, marked.data() + j, sizeof word);
          if ((word & 0x0202020202020202ull) == 0) {  // none of the 8 above the surface
            j += 8;
            continue;
          }
        }
        block_above[n_block] = cloud[b0 + j];
        n_block += (marked[j] >> 1) & 1u;
        ++j;
      }
      above.resize(n_before + n_block);
      // The support sample from the block just read (still in cache).
      for (; support && next_support < b0 + nb; next_support += stride) {
        const Eigen::Vector3f q = rot * (cloud[next_support] - origin);
        support_sample_[n_support] = q;
        n_support += static_cast<std::size_t>(marked[next_support - b0] & 1) & static_cast<std::size_t>(q.y() > 0.05f);
      }
    }
    support_sample_.resize(n_support);
    support_tangent_.resize(n_support);
    for (std::size_t i = 0; i < n_support; ++i) support_tangent_[i] = support_sample_[i].x() / support_sample_[i].y();
    result.cloud_points = kept;
    above_capacity_hint_ = above.capacity();
  }
  result.times.above_ms = ms_since(t0);

  // Not in the paper: the local water level ahead (water_level.hpp), measured on the sample just drawn.
  t0 = Clock::now();
  if (config_.level.enabled) result.water_level = fit_water_level(support_sample_, config_.range.max_range_m, config_.level);
  result.times.level_ms = ms_since(t0);

  // The cut of the points above at epsilon(forward) plus the level where they are (water_level.hpp).
  const WaterLevelCut cut =
      WaterLevelCut::of(result.water_level, above_options.epsilon_m, above_options.near_epsilon_m, epsilon_range_m_);
  // Stereo: a water point's height spread per metre of depth, h sigma_d / (f b), for the two stages below
  // that ask what stands clearly above the water (WaterClearance).
  const double focal_baseline = geometry_ ? geometry_->focal_px() * geometry_->baseline_m() : 0.0;
  const double height_spread_per_m =
      focal_baseline > 0.0 ? result.plane.offset() * density_options_.disparity_noise_px / focal_baseline : 0.0;

  // Stereo, not in the paper: the points of upright surfaces below that cut (upright_points.hpp) join the
  // points above, after those step 7 kept.
  t0 = Clock::now();
  const std::size_t n_step7 = result.above_water.points.size();
  if (disparity16 != nullptr && geometry_ && config_.upright.enabled) {
    UprightInput upright;
    upright.q = geometry_->q;
    upright.frame = result.frame;
    upright.cut = cut;
    upright.water_level = &result.water_level;
    upright.min_range2 = rmin2;
    upright.max_range2 = rmax2;
    upright.thin2 = static_cast<float>(density_options_.thin_within_m * density_options_.thin_within_m);
    upright.point_stride_px = stereo_->options().point_stride_px;
    upright.min_disparity = stereo_->options().min_disparity;
    upright.height_spread_per_m = height_spread_per_m;
    result.upright_points = static_cast<long>(
        upright_points_below_cut(*disparity16, upright, config_.upright, result.above_water.points));
  }
  result.times.upright_ms = ms_since(t0);

  // 8-9: PointDensity <- PDEstimation(AboveSurface) (voxels + 3D box filter); 3Dblobs <- Threshold.
  // With a local water level, or an epsilon that falls towards the camera, step 7's points are cut again
  // at `cut`, in the voxelisation's pass to the plane frame (the upright points are not).
  t0 = Clock::now();
  if (result.water_level.applied || !one_epsilon) {
    voxelise_above(result.above_water.points, cut, result.frame, density_options_, grid_, n_step7);
  } else {
    voxelise(result.above_water.points, result.frame, density_options_, grid_);
  }
  threshold_density(grid_, result.frame, density_options_, 1.0, density_, tmp_);
  result.grid_dims = grid_.dims;
  result.marked_voxels = density_.marked_cells;
  result.times.density_ms = ms_since(t0);

  // 10-11: Objects <- FloodFill(3Dblobs); Obstacles <- MeanMinMax(Objects).
  t0 = Clock::now();
  // Stereo: the colour left image the skirt test, the mirror test and the colour growth read, through the
  // rectification maps, with the disparities for the mirror test's depth lookups (none: they do nothing).
  const LeftImage image = geometry_ && left != nullptr
                              ? LeftImage{*left, geometry_->left_map_x, geometry_->left_map_y,
                                          disparity16 != nullptr ? *disparity16 : cv::Mat(), geometry_->q}
                              : LeftImage{};
  // Stereo: where the matcher found a disparity, for the hidden-base rule and the enclosure test.
  std::optional<MatchedMask> matched;
  {
    if (disparity16 != nullptr && stereo_ &&
        (config_.objects.min_hidden_below > 0.0 || config_.enclosed.enabled ||
         config_.bridge.occluded_gaps || config_.flanks.enabled)) {
      const StereoOptions& so = stereo_->options();
      matched = matched_mask(*disparity16, so.min_disparity, so.num_disparities, so.block_size_px, geometry_->p1,
                             geometry_->focal_px() * geometry_->baseline_m());
    }
    // The support-test sample grouped by bearing, so that each component reads only its wedge.
    SupportInput& support = support_;
    bin_support_sample(support_sample_, support_tangent_, 256, support, binned_support_, support_bin_);
    support.plane_points = &binned_support_;
    support.camera_height_m = result.plane.offset();
    support.water_level = &result.water_level;
    support.matched = matched ? &*matched : nullptr;
    support.depth_spread_per_m2 = density_options_.disparity_noise_px /
                                  std::max(1e-9, density_options_.focal_px * density_options_.baseline_m);
    ObstacleResult objects = extract_obstacles(result.above_water.points, grid_, density_, result.frame,
                                               config_.objects, &labels_, &support);
    result.rejected_floating = objects.rejected_floating;
    result.rejected_see_through = objects.rejected_see_through;
    result.rejected_slope = objects.rejected_slope;
    result.slope_slices = objects.slope_slices;
    result.kept_hidden_base = objects.kept_hidden_base;
    result.obstacles = std::move(objects.obstacles);
    // Not in the paper: reflection patches the flood fill joined to an object's side (skirt_test.hpp).
    if (geometry_ && left != nullptr && config_.skirts.enabled && config_.reflections.enabled) {
      SkirtInput skirt;
      skirt.frame = &result.frame;
      skirt.p1 = geometry_->p1;
      skirt.image_width = geometry_->image_size.width;
      skirt.image_height = geometry_->image_size.height;
      skirt.camera_height_m = result.plane.offset();
      skirt.water_level = &result.water_level;
      skirt.left = &image;
      skirt.boxes = config_.boxes;
      skirt.reflections = config_.reflections;
      result.skirts = cut_reflected_skirts(result.obstacles, skirt, config_.skirts);
    }
    // Stereo: objects found from their tops are widened over their flanks below the cut (flank_growth.hpp).
    if (matched) {
      FlankInput flank;
      flank.mask = &*matched;
      flank.water_level = &result.water_level;
      flank.height_spread_per_m = height_spread_per_m;
      flank.depth_spread_per_m2 = support_.depth_spread_per_m2;
      flank.forward_tolerance_m = config_.objects.see_through_tolerance_m;
      flank.fattening_px = static_cast<int>(std::floor(config_.flanks.fattening_blocks * stereo_->options().block_size_px));
      flank.cut = cut;
      result.widened_flanks = grow_flanks(result.obstacles, result.frame, flank, config_.flanks, config_.boxes);
    }
  }
  result.times.objects_ms = ms_since(t0);

  // Section 4: cuboids -> image boxes, too-small and overlapping boxes filtered.
  t0 = Clock::now();
  if (geometry_) {
    result.boxes = project_obstacles(result.obstacles, result.frame, geometry_->p1, geometry_->image_size.width,
                                     geometry_->image_size.height, config_.boxes, &result.water_level);
    // Not in the paper: boxes that are a farther obstacle's reflection (the mirror test).
    if (left != nullptr) {
      result.reflections = drop_reflections(result.obstacles, geometry_->p1, result.plane.offset(), image,
                                            config_.reflections, result.boxes);
    }
    // Not in the paper: boxes that are a patch of wrong disparities on a nearer obstacle (enclosed_test.hpp).
    if (matched && config_.enclosed.enabled) {
      result.enclosed = drop_enclosed_fragments(result.obstacles, *matched, support_.depth_spread_per_m2,
                                                config_.objects.see_through_tolerance_m, config_.enclosed, result.boxes);
    }
    // Not in the paper: two boxes at one depth with no water seen between them are one (box_bridge.hpp).
    if (matched && config_.bridge.occluded_gaps) {
      result.bridge = bridge_occluded_gaps(result.obstacles, *matched, support_.depth_spread_per_m2,
                                            config_.objects.see_through_tolerance_m, config_.bridge, result.boxes);
    }
    // Not in the paper: boxes widened over the unmatched pixels of their obstacle's colour (colour_growth.hpp).
    if (matched && left != nullptr && config_.colour_growth.enabled) {
      result.colour_growth = grow_boxes_by_colour(result.obstacles, *matched, image, config_.colour_growth, result.boxes);
    }
    // Not in the paper: low, wide boxes under the paper's epsilon are wave crests (box_projection.hpp).
    drop_wave_crests(result.obstacles, config_.above.epsilon_m, config_.boxes, result.boxes);
  }
  result.times.boxes_ms = ms_since(t0);
}

}  // namespace tidewatch::surface
