#pragma once
// Bridging a gap hidden by a nearer obstacle (not in the paper; stereo input only): one obstacle's box
// takes another's at the same depth when the pixels between them show something nearer than both.
//
// A boat with a buoy in front of its middle is seen as two parts at one depth, the buoy between them.
// For two kept boxes A (more member points) and B they are one obstacle when
//  - their forward extents (plane frame) overlap when each is grown by forward_margin_m, and their nearest
//    points (range_m) differ by at most forward_margin_m plus the support test's margin
//    (see_through_tolerance_m + 3 dz(Z) at the farther one);
//  - the rows of both boxes cover at least min_row_overlap of the shorter box's height;
//  - a gap of columns lies between them, at most max_gap_m wide at A's nearest depth and wholly right of
//    MatchedMask::first_column;
//  - at most max_farther_share of the gap's pixels are matched farther than both far sides (by the
//    support test's margin): the water behind is not seen through the gap;
//  - at least min_occluded_share of them are matched nearer than both near sides (by that margin). With
//    occluder_boxes, an unmatched gap pixel inside the box of a kept obstacle nearer than both, standing
//    between them (its box within the columns the two span), counts as nearer too, when such boxes cover
//    at least min_occluder_cover of the gap: block matching leaves the plain body of a buoy in front
//    unmatched.
// Then A's box becomes the union of the two and B's is dropped. Boxes are visited from the fewest member
// points up, each joined into the first A found in order of decreasing points.
#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace tidewatch::surface {

struct BridgeOptions {
  bool occluded_gaps = true;          ///< run the stage (stereo input only)
  double max_gap_m = 3.0;             ///< widest gap bridged, metres at A's nearest depth, (0, 100]
  double forward_margin_m = 0.5;      ///< forward extents overlap when grown by this, metres, [0, 100]
  double min_row_overlap = 0.5;       ///< shared rows, share of the shorter box's height, (0, 1]
  double max_farther_share = 0.2;     ///< share of the gap's pixels matched farther than both, [0, 1)
  double min_occluded_share = 0.5;    ///< share of the gap's pixels matched nearer than both, (0, 1]
  /// An unmatched gap pixel inside the box of a kept obstacle nearer than both counts as nearer
  bool occluder_boxes = true;
  double min_occluder_cover = 0.8;    ///< ... when those boxes cover at least this share of the gap, (0, 1]
};

void validate(const BridgeOptions& options);  ///< throws std::invalid_argument naming the field

struct BridgeResult {
  std::vector<int> joined_into;  ///< per obstacle: the obstacle whose box took its box, or -1
  /// per obstacle joined: its gap's share of unmatched pixels and of pixels matched farther than both
  std::vector<double> gap_unmatched, gap_farther, gap_nearer;
  int joined = 0;
};

/// Joins boxes across gaps hidden by a nearer obstacle in `boxes` (one per obstacle): widens the taking box,
/// clears boxes.kept for the taken one. depth_spread_per_m2 is sigma_d / (f b), tolerance_m the support
/// test's see_through_tolerance_m.
BridgeResult bridge_occluded_gaps(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                   double depth_spread_per_m2, double tolerance_m, const BridgeOptions& options,
                                   BoxResult& boxes);

}  // namespace tidewatch::surface
