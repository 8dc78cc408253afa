#pragma once
// The surface-vessel obstacle detector: paper 002, Algorithm 1 ("plane pop-out").
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/core/point_cloud.hpp"
#include "tidewatch/surface/stereo_cloud.hpp"
#include "tidewatch/surface/unseen_base.hpp"
#include "tidewatch/surface/water_level.hpp"
#include "tidewatch/surface/water_plane.hpp"

namespace tidewatch::surface {

/// Wall-clock time per stage, milliseconds.
struct StageTimes {
  double rectify_ms = 0, stereo_ms = 0, reproject_ms = 0;  ///< step 2 (stereo input only)
  double range_ms = 0;      ///< drawing the in-range subset the plane fit scores
  double plane_ms = 0;      ///< steps 3-6
  double level_ms = 0;      ///< the local water level's fit (level.*; not in the paper)
  double above_ms = 0;      ///< step 7
  double upright_ms = 0;    ///< stereo: the upright points below the cut (upright.*; not in the paper)
  double density_ms = 0;    ///< steps 8-9 (voxelise, box filter, threshold); with the level, its cut (voxelise_above)
  double objects_ms = 0;    ///< steps 10-11 (flood fill, MeanMinMax), the support test and the hidden-base rule
  double boxes_ms = 0;      ///< section 4 box projection and filtering
  double post_stereo_ms() const { return range_ms + plane_ms + level_ms + above_ms + upright_ms + density_ms + objects_ms + boxes_ms; }
  double total_ms() const { return rectify_ms + stereo_ms + reproject_ms + post_stereo_ms(); }
};

struct DetectionResult {
  WaterPlaneResult plane;          ///< SeaSurface
  PlaneFrame frame;                ///< plane-aligned frame of the voxel grid
  WaterLevelResult water_level;    ///< local water level ahead, added to epsilon (level.*; not in the paper)
  PointCloud above_water;          ///< AboveSurface (camera frame), thinned near the camera (above.thin_face_points), then from a stereo pair the upright points below the cut (upright.*); obstacles' members index into it
  std::vector<Obstacle> obstacles; ///< Obstacles (MeanMinMax), nearest first
  BoxResult boxes;                 ///< per obstacle; empty when no camera projection is known
  ReflectionResult reflections;    ///< the mirror test per obstacle (stereo with a colour left image only)
  SkirtResult skirts;              ///< reflection patches cut off the objects' sides (stereo, colour; skirts.*)
  EnclosedResult enclosed;         ///< the enclosure test per obstacle (stereo only; enclosed.*)
  BridgeResult bridge;             ///< boxes joined across unmatched gaps (stereo only; bridge.*)
  ColourGrowthResult colour_growth;  ///< boxes widened over their obstacle's colour (stereo; colour_growth.*)
  long input_points = 0;           ///< points before the range limits (stereo: valid disparities)
  long cloud_points = 0;           ///< points within the range limits
  long marked_voxels = 0;          ///< thresholded voxels (3Dblobs)
  int rejected_floating = 0;       ///< objects dropped by objects.max_base_height_m
  int rejected_see_through = 0;    ///< objects dropped by the support test (objects.max_see_through)
  int rejected_slope = 0;          ///< objects dropped by the slope test (objects.min/max_rise_angle_deg)
  int slope_slices = 0;            ///< slices removed from objects by the slope test (objects.rise_slice_m)
  int kept_hidden_base = 0;        ///< floating objects kept over a nearer object (objects.min_hidden_below)
  long upright_points = 0;         ///< stereo: points of upright surfaces added below the cut (upright.*)
  int widened_flanks = 0;          ///< obstacles widened over their flanks below the cut (flanks.*)
  std::array<int, 3> grid_dims{0, 0, 0};
  bool imu_available = false;      ///< an IMU sample was given (and imu.use_imu)
  StageTimes times;
};

class SurfaceDetector {
 public:
  /// `geometry` is needed by detect_stereo (matcher, Q) and for image boxes; without it detect_cloud
  /// reports obstacles without boxes. Throws ConfigError for an invalid config.
  explicit SurfaceDetector(const SurfaceConfig& config, std::optional<StereoGeometry> geometry = std::nullopt);

  /// Algorithm 1 on a stereo pair (raw when the geometry has rectification maps, else rectified).
  DetectionResult detect_stereo(const cv::Mat& left, const cv::Mat& right, const std::optional<ImuAttitude>& imu);
  /// Algorithm 1 from step 3 on a stereo result computed elsewhere (StereoCloud::compute with this
  /// detector's geometry and stereo options, e.g. on another thread): the same as detect_stereo after
  /// its matching step, including the rules that read the disparity image.
  /// `left`: the left image as given to detect_stereo (raw when the geometry has rectification maps), for
  /// the mirror test (reflections.*); empty or grey: the test is not run.
  DetectionResult detect_stereo_result(const StereoCloudResult& stereo, const std::optional<ImuAttitude>& imu,
                                       const cv::Mat& left = cv::Mat());
  /// Algorithm 1 from step 3 on any camera-frame cloud (the range limits are applied first).
  DetectionResult detect_cloud(const PointCloud& cloud, const std::optional<ImuAttitude>& imu);

  const SurfaceConfig& config() const { return config_; }
  const std::optional<StereoGeometry>& geometry() const { return geometry_; }
  /// IMU-predicted plane normal for an attitude (with the configured mount).
  Eigen::Vector3d imu_normal(const ImuAttitude& imu) const;
  /// above.epsilon_range_m as applied: scaled by the calibration's f b (above.epsilon_range_focal_baseline_px_m).
  double epsilon_range_m() const { return epsilon_range_m_; }

 private:
  /// Steps 3-11 and the boxes; with apply_range the range limits are applied on the way.
  /// `disparity16`: the stereo matcher's output (stereo input; the hidden-base rule), else null;
  /// `left`: the colour left image for the mirror test, else null.
  void detect_from_cloud(const std::vector<Point3f>& cloud, bool apply_range, const std::optional<ImuAttitude>& imu,
                         const cv::Mat* disparity16, const cv::Mat* left, DetectionResult& result);

  SurfaceConfig config_;
  DensityOptions density_options_;
  double epsilon_range_m_ = 0.0;  // above.epsilon_range_m, scaled for the calibration
  std::optional<StereoGeometry> geometry_;
  std::optional<StereoCloud> stereo_;
  // Buffers reused from frame to frame (no state carried between frames).
  VoxelGrid grid_;
  DensityResult density_;
  std::vector<std::uint16_t> tmp_;
  std::vector<Point3f> plane_sample_;
  /// Last frame's above-water capacity, reserved up front (a result's above_water may so hold spare room,
  /// up to the largest frame's).
  std::size_t above_capacity_hint_ = 0;
  std::vector<Eigen::Vector3f> support_sample_;  ///< plane-frame subsample of the whole cloud (support test)
  std::vector<float> support_tangent_;            ///< lateral / forward of each support_sample_ point
  std::vector<std::uint8_t> support_bin_;         ///< its bearing bin (256 bins)
  std::vector<Eigen::Vector3f> binned_support_;  ///< support_sample_ grouped by bearing bin
  SupportInput support_;                         ///< bins of binned_support_
  FloodFillResult labels_;
};

}  // namespace tidewatch::surface
