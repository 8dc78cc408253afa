#pragma once
// Obstacle cuboids projected into the left rectified image (paper 002, section 4).
//
// The plane-frame box of each obstacle (extended down to the water, height 0, when extend_to_water: the
// points within epsilon of the water were removed as water, but the obstacle reaches it; with
// bottom_at_water_level, not in the paper, down to the measured local water level at its near side,
// water_level.hpp, which lies up to a few centimetres above the plane ahead) gives 8 corners,
// projected with the 3x4 rectified projection matrix P1; the box is their bounding rectangle clipped to
// the image. Corners closer than min_depth_m to the image plane are moved to that depth first.
//
// Filtering (section 4: "overlapping and too small boxes were filtered out"):
//  1. boxes with area < min_area_px2 (after clipping) are dropped;
//  2. the remaining boxes are visited by decreasing member point count; a box is dropped when the
//     intersection with an already kept box covers at least max_overlap_fraction of its own area and
//     (not in the paper) the two obstacles' plane-frame footprints, grown by overlap_3d_margin_m, meet:
//     a box overlapping in the image only because its obstacle is in front of a larger one (a boat before a
//     pier) is a different obstacle, not a duplicate. A negative margin gives the image-only filter.
//     The footprints are the members' footprint_percentile-th to (100 - footprint_percentile)-th
//     percentiles of lateral and forward (from at most 512 evenly spaced members): stereo depth noise
//     grows with the square of the range and stretches a far obstacle's min/max extents towards the
//     camera by metres, onto an obstacle in front of it. Obstacles without member points use their min/max
//     extents.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

struct ImageBox {
  double x = 0, y = 0, width = 0, height = 0;  ///< pixels, left rectified image
  double area() const { return width * height; }
  /// Area of the intersection with `o` (0 when they do not meet), px^2.
  double intersection_area(const ImageBox& o) const {
    const double iw = std::min(x + width, o.x + o.width) - std::max(x, o.x);
    const double ih = std::min(y + height, o.y + o.height) - std::max(y, o.y);
    return iw > 0 && ih > 0 ? iw * ih : 0.0;
  }
  /// The pixels it touches: the rectangle rounded outwards to whole pixels (not clipped).
  cv::Rect pixel_rect() const {
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const int x1 = static_cast<int>(std::ceil(x + width)), y1 = static_cast<int>(std::ceil(y + height));
    return {x0, y0, x1 - x0, y1 - y0};
  }
};

struct BoxOptions {
  double min_area_px2 = 25.0;          ///< smaller boxes are dropped, px^2, [0, 1e8]
  double max_overlap_fraction = 0.5;   ///< drop a box covered by a kept box to this share, (0, 1]
  /// ... only when the two footprints (lateral x forward), each grown by this, meet; < 0: image only, m
  double overlap_3d_margin_m = 0.5;
  /// ... footprints from this percentile to 100 minus it of the members' lateral and forward; 0 = min/max, %
  double footprint_percentile = 2.0;
  bool extend_to_water = true;         ///< cuboid bottom at the water (height 0) instead of the lowest point
  double min_depth_m = 0.1;            ///< corners are clamped to at least this camera depth, m
  /// The box's top edge at the highest member's row where that is below the cuboid's top (the cuboid's
  /// near top corners, which stereo depth noise and an oblique hull put nearer than any point that high)
  bool top_from_members = true;
  /// With extend_to_water: the bottom at the measured local water level under the obstacle's near side
  /// (water_level.hpp) instead of the plane, where a level is given
  bool bottom_at_water_level = true;
  /// Not in the paper: a kept box whose obstacle's top stands less than the paper's epsilon above the
  /// plane (above.epsilon_m, given to drop_wave_crests) and whose box is more than this many times wider
  /// than tall is dropped as a wave crest (see drop_wave_crests); 0 = off
  double crest_min_aspect = 3.0;
};

/// Bounding rectangle of the projections of `corners` (camera frame) with `p1` (3x4), clipped to
/// [0, width) x [0, height). Empty (zero area) when nothing is in the image.
ImageBox project_cuboid(const std::array<Eigen::Vector3d, 8>& corners, const Eigen::Matrix<double, 3, 4>& p1,
                        int image_width, int image_height, double min_depth_m);

/// The smallest image row (P1) of an obstacle's member points in front of the camera; +inf when none.
double highest_member_row(const Obstacle& obstacle, const Eigen::Matrix<double, 3, 4>& p1);

/// One obstacle's image box: its view-frame cuboid (bottom at the water when options.extend_to_water)
/// through project_cuboid, its top lowered to highest_member_row when options.top_from_members. What
/// project_obstacles computes for each obstacle before filtering.
ImageBox obstacle_box(const Obstacle& obstacle, const PlaneFrame& frame, const Eigen::Matrix<double, 3, 4>& p1,
                      int image_width, int image_height, const BoxOptions& options,
                      const WaterLevelResult* water_level = nullptr);

/// An obstacle's plane-frame footprint for the overlap filter: lateral (x) and forward (y), m.
struct Footprint {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
};

/// The footprint the overlap filter compares (see the filtering notes above): the members' percentile-th
/// and (100 - percentile)-th lateral and forward, over at most 512 members evenly spaced in their order
/// (rank floor(p / 100 * (m - 1)) and its mirror of the m sorted values); min/max_plane for percentile 0,
/// or no member points.
Footprint obstacle_footprint(const Obstacle& obstacle, const PlaneFrame& frame, double percentile);

struct BoxResult {
  std::vector<ImageBox> boxes;      ///< one per obstacle (same order)
  std::vector<bool> kept;           ///< after the section-4 filter
  int dropped_small = 0;
  int dropped_overlap = 0;
  int dropped_crest = 0;  ///< by drop_wave_crests

  /// The kept boxes, in order, as rectangles (what a scorer or a drawing takes).
  std::vector<cv::Rect2d> kept_rects() const;
};

BoxResult project_obstacles(const std::vector<Obstacle>& obstacles, const PlaneFrame& frame,
                            const Eigen::Matrix<double, 3, 4>& p1, int image_width, int image_height,
                            const BoxOptions& options, const WaterLevelResult* water_level = nullptr);

/// Wave crests (not in the paper): drops each kept box whose obstacle's highest point is less than
/// `epsilon_m` above the plane (max_plane.z) and whose box is more than options.crest_min_aspect times
/// as wide as it is tall; returns how many (also added to boxes.dropped_crest). Such an object exists only
/// because the cut was lowered below the paper's epsilon near the camera (above.near_epsilon_m) or
/// because upright points below the cut joined it, both for swimmers' heads, which are about as wide as
/// they are tall (box aspect up to 2.3 in revision 19's runs); a swell crest or a run of false
/// matches along the water is wide and low. An obstacle that stands as high as epsilon_m is never
/// dropped, so this removes nothing the paper's detector would have found. Off when crest_min_aspect is 0.
int drop_wave_crests(const std::vector<Obstacle>& obstacles, double epsilon_m, const BoxOptions& options,
                     BoxResult& boxes);

}  // namespace tidewatch::surface
