#pragma once
// Per-frame ground truth of the synthetic maritime stereo stream, stored as
// DIR/ground_truth/%08d.json next to the MODD2-layout images.
//
// Frames: `centre_m` and the 3D quantities are in the LEFT RECTIFIED CAMERA frame of that frame
// (x right, y down, z forward, metres, origin at the left camera centre); `box_px` is in the left
// rectified image (pixels, x, y = top-left corner, width, height, clipped to the image).
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace tidewatch::sim {

class TruthError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MaritimeObstacleTruth {
  int id = 0;                  ///< stable over the sequence, >= 1
  std::string kind;            ///< "buoy", "boat", "swimmer", "pier", "ship"
  /// Centre of the bounding box of the part above the water level at the obstacle (the wave height at its
  /// centre for floating obstacles, the mean level for piers and ships).
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  /// Extent of that part along the level world axes (x across, y up, z along
  /// the zero-yaw view direction), metres.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  cv::Rect2d box_px;           ///< bounding box of the projected silhouette above water, clipped to the image
  double distance_m = 0.0;     ///< |centre_m|: distance from the left camera centre to the centre
  double nearest_m = 0.0;      ///< distance from the left camera centre to the nearest surface point
  bool moving = false;         ///< moves with a constant velocity
  bool truncated = false;      ///< the silhouette was cut by the image border
  /// Share of the obstacle's unoccluded above-water silhouette inside the left image (silhouette_px pixels)
  /// where it is the nearest surface, i.e. not hidden behind a nearer obstacle. Set by
  /// MaritimeRenderer::render() from the ray-cast labels; -1 = not computed (MaritimeRenderer::truth()).
  double visible_fraction = -1.0;
  long silhouette_px = -1;     ///< pixels of that silhouette in the left image; -1 = not computed
  /// Bounding box of the left-image pixels where the obstacle is the nearest surface above the water
  /// (the part of box_px not hidden by nearer obstacles: what an annotator would box). Set with
  /// visible_fraction; empty when not computed or nothing is visible.
  cv::Rect2d visible_box_px;
};

struct MaritimeFrameTruth {
  int index = 0;
  double time_s = 0.0;
  std::vector<MaritimeObstacleTruth> obstacles;  ///< only those with a visible box
  /// Left-image boxes of reflections and glints rendered with a disparity that is not the water's:
  /// stereo matching there puts points above the water (paper 002, Fig. 2).
  std::vector<cv::Rect2d> distractor_boxes;
  std::vector<std::string> distractor_kinds;  ///< "reflection" or "glint", parallel to distractor_boxes
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  ///< true attitude (io/imu.hpp convention)
  double camera_height_m = 0.0;  ///< left camera centre above the mean water level
  /// Water plane in the left camera frame: n . X + d = 0 with n the unit UP normal, d = camera height.
  Eigen::Vector3d water_normal = Eigen::Vector3d(0, -1, 0);
  double water_offset_m = 0.0;
  /// Upper boundary of the water region in the left image, one point per sampled column, left to right.
  std::vector<cv::Point2d> sea_edge;
};

nlohmann::json truth_to_json(const MaritimeFrameTruth& truth);
/// Throws TruthError naming `source` and the offending field (missing, wrong type, non-finite, bad box).
MaritimeFrameTruth truth_from_json(const nlohmann::json& json, const std::string& source);

void write_maritime_truth(const std::string& path, const MaritimeFrameTruth& truth);
/// Throws TruthError for a missing file, invalid JSON (with the parser's position) or a bad field.
MaritimeFrameTruth read_maritime_truth(const std::string& path);
/// The same from the text of such a file; `source` names it in messages.
MaritimeFrameTruth parse_maritime_truth(const std::string& text, const std::string& source);

}  // namespace tidewatch::sim
