#pragma once
// The mirror test (not in the paper): drop a kept box that is the water's reflection of a farther
// obstacle above it.
//
// Paper 002 (Fig. 2) names reflections on the water as a source of false stereo matches and leaves them
// to tracking. A reflection has two traits a real obstacle in front of a farther one does not share at
// once:
//  - geometry: it lies in the image directly under the farther obstacle, its top at that obstacle's
//    water line (the mirror image starts where the object meets the water), and it is wholly below the
//    camera (the false match puts it between the camera and the water line);
//  - colour: it is the object's colour blended into the water's. With W the water's colour beside the
//    candidate, A the object's colour just above its water line and B the candidate's colour, a
//    reflection gives B - W = t (A - W) with 0 < t <= 1 (t = reflectance x opacity); a buoy in front of
//    a boat has its own colour, off that line.
//   That line is one case of a wider model, the two-source mix B = a A + b W: the reflected object's
//   light scaled by the water's reflectance, plus a share of the water's own look (the part that is not
//   the sky's reflection the object replaces). On the line, a = t and b = 1 - t; off it, a may exceed 1
//   (A is read from the object's lowest rows, often in shade, while its mirror image shows the lit parts
//   too) and b need not be 1 - t. With mix_test, a candidate is also a reflection when the
//   least-squares a and b lie in [mix_min_object_share, mix_max_object_share] and
//   [mix_min_water_share, mix_max_water_share] and the fit leaves at most mix_max_residual of |A - W|.
//   The water share is what separates it from an obstacle in front of a farther one of the same colour
//   (a red buoy before a red buoy: B = 0.85 A + 0.05-0.1 W in revision 19's runs), which
//   carries no water; A and W must be at least mix_min_sine apart in direction, or a and b are not
//   determined.
// Geometry alone does not separate them (the geometry of a false match at k times the water's disparity
// under an object's water line is that of a real object at 1/k of its range; docs/surface.md, "a mirror
// rule"), so both must hold. A candidate whose object has too little contrast with the water, or where
// too few water pixels can be sampled, is kept (the test is inconclusive, not a pass).
//
// Colours are the mean BGR (0-1) of the members' pixels: each member point is projected with P1 into
// the rectified left image and, when the geometry has rectification maps, looked up in the raw image
// through them. The object's colour uses only its members in the lowest lower_rows_fraction of its box
// (the part a reflection just under the water line mirrors: a boat's hull, not its cabin). The water's
// is the per-channel median of a grid of pixels in two strips beside the candidate's box, from
// water_strip_from to water_strip_to box widths off each side, over its rows.
//
// The mirrored object need not be detected: one beyond the range limit (a boat at 30 m) casts a
// reflection whose false match lands at 12 m. A candidate below the camera with no detected object in
// mirror geometry (when use_image_above) takes as the object's colour the per-channel median of the
// strip of image just above its box (above_rows_fraction of its height, at least 3 rows, over the middle
// 60 % of its columns). Over open water that strip is water, the contrast is low and the test is
// inconclusive; a real obstacle in front of a farther one keeps its own colour. The strip must also be
// behind the candidate: the median depth of its matched pixels (from the disparity image and Q) at least
// min_range_gap_m beyond the candidate's centre depth; with fewer than 8 matched pixels there, or no
// disparity image, the test is inconclusive. (Without this, the upper part of a false patch, split off
// the candidate by the epsilon cut, would pass for the object it mirrors.) And the strip must be an
// object, not farther water: its colour at least min_contrast from the water beside the strip itself
// (the same water_strip_from / _to strips, at the strip's rows). The sea's colour changes with range, so
// farther water above a swimmer differs from the water beside the swimmer, and a swimmer whose colour
// happens to lie along that change would otherwise pass for a reflection (seen on seed 14).
//
// The residual may be larger (mirror_colour_residual 0.45 against max_colour_residual 0.25) when the
// object is a detected one and the candidate is about as tall as it in the image, as its mirror image
// is: at least mirror_height_fraction (0.5) of its box height. The reflection patches the looser
// limit adds were mostly 0.5-2.2 times their object's height; the real obstacles in front of a farther
// one whose colour came within 0.45 of the line were swimmers in front of boats and ships, 0.12-0.36
// of it (docs/surface.md, "A reflection is as tall as its object"). Under min_mirror_height_fraction
// (0.3) of the object's box height a candidate is not in mirror geometry with that object at all: of the
// boxes the test dropped against a detected object in revision 16's runs, those under 0.3 of
// its height were 35 swimmers and 12 reflection patches, those from 0.5 up 180 patches and no obstacle
// (docs/surface.md, "Too short to be its mirror image").
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <limits>
#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"

namespace tidewatch::surface {

struct ReflectionOptions {
  bool enabled = true;                 ///< run the test when a colour left image is given
  double min_range_gap_m = 1.0;        ///< the object is at least this much farther than the candidate, m
  double min_column_overlap = 0.5;     ///< share of the candidate's box width under the object's box, (0, 1]
  double max_top_gap_fraction = 0.3;   ///< |candidate top - object bottom| <= this x object height + top_gap_px
  double top_gap_px = 4.0;             ///< px
  /// ... and the candidate's box at least this share of the object's box height (a mirror image is about
  /// as tall as its object); 0 = any height
  double min_mirror_height_fraction = 0.3;
  double lower_rows_fraction = 0.4;    ///< object colour from members in this lowest share of its box, (0, 1]
  double water_strip_from = 0.25;      ///< water strips start this many candidate widths off each side
  double water_strip_to = 0.75;        ///< ... and end here
  double min_contrast = 0.08;          ///< |A - W| below this (0-1 colour units): inconclusive, kept
  double min_colour_share = 0.25;      ///< t: the candidate carries at least this share of the object's colour
  double max_colour_share = 0.9;       ///< ... and at most this (a reflection is darker than its object)
  double max_colour_residual = 0.25;   ///< |B - W - t (A - W)| / |A - W| at most this
  /// ... or at most this when A is a detected object and the candidate's box is at least
  /// mirror_height_fraction of that object's box height (a mirror image is as tall as its object)
  double mirror_colour_residual = 0.45;
  double mirror_height_fraction = 0.5;  ///< see mirror_colour_residual, (0, 10]
  bool use_image_above = true;         ///< no detected object above: the image strip above the candidate
  double above_rows_fraction = 0.3;    ///< that strip's height, share of the candidate's box height
  /// The two-source mix (see the header): also a reflection when B = a A + b W (least squares over the
  /// three channels) with a and b in these ranges and a small residual
  bool mix_test = true;
  double mix_min_object_share = 0.6;   ///< a at least this ...
  double mix_max_object_share = 2.0;   ///< ... and at most this (A, read near the water line, may be in shade)
  double mix_min_water_share = 0.12;   ///< b at least this (an opaque obstacle in front carries no water) ...
  double mix_max_water_share = 0.5;    ///< ... and at most this
  double mix_max_residual = 0.05;      ///< |B - a A - b W| / |A - W| at most this
  /// A and W at least this far apart in direction (|A x W| / |A| |W|), else no mix fit, (0, 1]
  double mix_min_sine = 0.1;
};

void validate(const ReflectionOptions& options);  ///< throws std::invalid_argument naming the field

/// The check of one obstacle's box (one per obstacle; not `checked`: not a candidate, i.e. not kept,
/// reaching above the camera, or with neither an object in mirror geometry nor use_image_above; the
/// colour fields are NaN when not computed).
struct ReflectionCheck {
  bool checked = false;
  int object = -1;                 ///< index of the obstacle it would mirror; -1: the image strip above
  double colour_share = std::numeric_limits<double>::quiet_NaN();     ///< t
  double colour_residual = std::numeric_limits<double>::quiet_NaN();  ///< relative residual
  double contrast = std::numeric_limits<double>::quiet_NaN();         ///< |A - W|
  double strip_depth_m = std::numeric_limits<double>::quiet_NaN();    ///< image-strip path: its median depth
  double strip_contrast = std::numeric_limits<double>::quiet_NaN();   ///< ... its colour against the water beside it
  double mix_object_share = std::numeric_limits<double>::quiet_NaN();  ///< a of the two-source mix
  double mix_water_share = std::numeric_limits<double>::quiet_NaN();   ///< b
  double mix_residual = std::numeric_limits<double>::quiet_NaN();      ///< |B - a A - b W| / |A - W|
  /// The three colours compared (BGR, 0-1): A, the object's; W, the water's; B, the candidate's; NaN
  /// until computed.
  Eigen::Vector3d object_bgr = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d water_bgr = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d candidate_bgr = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool reflection = false;         ///< judged a reflection: its box was dropped
};

struct ReflectionResult {
  std::vector<ReflectionCheck> checks;  ///< one per obstacle
  int dropped = 0;
};

/// Where the left image is read: `left` is the image given to the detector (BGR, 8 bit), raw when
/// map_x / map_y (rectified -> raw, CV_32F, of the rectified size) are given, else rectified.
struct LeftImage {
  cv::Mat image;
  cv::Mat map_x, map_y;
  cv::Mat disparity16;  ///< CV_16S, 16 x px, rectified (the matcher's output); empty: strip depth unknown
  cv::Matx44d q = cv::Matx44d::zeros();  ///< disparity-to-depth matrix for disparity16
};

/// Which strips beside a candidate's box give the water's colour: both (the test's), or only the left or
/// the right one (a candidate with its own object on the other side, skirt_test.hpp).
enum class WaterSides { kBoth, kLeft, kRight };

/// The test of one candidate (its members and image box) against the objects `obstacles` with their boxes
/// (those with `kept` set can be the object it mirrors; `self`, its own index there or any larger number,
/// is never its object). What drop_reflections does for each kept box below the camera; `checked` false
/// when disabled or without a colour image.
ReflectionCheck check_reflection(const Obstacle& candidate, const ImageBox& box, const std::vector<Obstacle>& obstacles,
                                 const std::vector<ImageBox>& boxes, const std::vector<bool>& kept, std::size_t self,
                                 const Eigen::Matrix<double, 3, 4>& p1, const LeftImage& left,
                                 const ReflectionOptions& options, WaterSides water_sides = WaterSides::kBoth);

/// Runs the test on the kept boxes of `boxes` (which it updates: reflections are no longer kept) and
/// returns the per-obstacle checks. `camera_height_m`: the camera's height above the plane. Obstacles
/// and boxes must have the same size. A grey or empty image gives no checks and drops nothing.
ReflectionResult drop_reflections(const std::vector<Obstacle>& obstacles,
                                  const Eigen::Matrix<double, 3, 4>& p1, double camera_height_m,
                                  const LeftImage& left, const ReflectionOptions& options, BoxResult& boxes);

/// The BGR (0-1) of the left image at rectified pixel (u, v) (rounded; through the maps when given);
/// false outside the image.
bool left_pixel(const LeftImage& left, double u, double v, Eigen::Vector3d& bgr);

/// Pixels read from the left image, for their per-channel median (robust to a stray object or glint).
struct ColourSamples {
  std::vector<double> channel[3];
  /// Adds the pixel at rectified (u, v) (left_pixel); nothing outside the image.
  void add(const LeftImage& left, double u, double v);
  /// The per-channel median; false with fewer than 8 pixels.
  bool median(Eigen::Vector3d& bgr);
};

/// Mean BGR (0-1) of the left-image pixels of `points` (camera frame; at most max_samples evenly
/// spaced, those with v >= min_row_px only); false when none falls in the image.
bool mean_point_colour(const std::vector<Point3f>& points, const Eigen::Matrix<double, 3, 4>& p1,
                       const LeftImage& left, double min_row_px, int max_samples, Eigen::Vector3d& colour);

}  // namespace tidewatch::surface
