#pragma once
// Bridging a gap (not in the paper; stereo input only): one obstacle's box takes another's at the same
// depth when the pixels between them do not show the water behind.
//
// A long hull painted plain is matched here and there but not as a body, and the flood fill gives two
// objects at one depth with a gap between their boxes (open seed 24: a boat 18.8 m away as its body and
// a sliver of its far end 1.4 m to the left). Two obstacles side by side on the water have the water
// between them, and within the rows of their boxes (above their water lines) that water is farther
// than both, textured and matched. So for two kept boxes A (more member points) and B:
//  - their forward extents (plane frame, min_plane.y to max_plane.y) overlap when each is grown by
//    forward_margin_m, and their nearest points (range_m) differ by at most forward_margin_m plus the
//    support test's margin (see_through_tolerance_m + 3 dz(Z) at the farther one): a long pier's
//    forward extent also covers a boat moored beside it,
//  - they share rows: the rows of both boxes cover at least min_row_overlap of the shorter box's height,
//  - they are apart in the image: a gap of columns between them, at most max_gap_m wide at A's nearest
//    depth (f max_gap_m / Z px) and wholly right of MatchedMask::first_column (left of it nothing is
//    ever matched),
//  - at most max_farther_share of the gap's pixels (its columns over the shared rows) are matched
//    farther than both obstacles' far sides (max_camera.z) by the support test's margin
//    (see_through_tolerance_m + 3 dz(Z)): the gap is not seen through to the water behind, and
//  - at least min_unmatched_share of them are unmatched: the plain body the matcher could not follow
//    (a swimmer in front of a boat has the boat's matched hull beside it, 1-27 % unmatched over the
//    open seeds, where the split hulls had 45-68 %),
// then A's box becomes the union of the two and B's is dropped.
//
// A gap hidden by a nearer surface (occluded_gaps, on by default): a boat with a buoy in front of its
// middle is seen as two parts at one depth, the buoy between them. The same tests hold but the last:
// instead, at least min_occluded_share of the gap's pixels are matched nearer than both obstacles' near
// sides (range_m) by the support test's margin -- the gap shows something in front, not the water behind
// and not an unmatched body. With occluder_boxes (on by default), an unmatched gap pixel inside the box
// of a kept obstacle nearer than both, standing between them (its box within the columns the two boxes
// span: not a pier's near end boxed across the image, pier seed 3), counts as hidden too, when such
// boxes cover at least min_occluder_cover (0.8) of the gap: the matcher leaves the plain body of a buoy
// in front unmatched (open seed 24: a boat 18.8 m away cut by a red spar buoy 8.1 m away, its bow a
// false positive beside the buoy), and a gap half buoy, half water is not hidden (open seed 41: a boat
// and a buoy 12 m away with a spar buoy between them over half the gap). A pier cut by a boat moored in
// front of it is joined the same way; the boat keeps its own box. The obstacles themselves are left as
// they are (B stays in the list, its box not kept). Boxes are visited from the fewest member points up,
// each joined into the first A found in order of decreasing points.
#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace tidewatch::surface {

struct BridgeOptions {
  /// Run it (stereo input only). Off by default: on the pier scenes it joins a boat moored at the pier
  /// into the pier's box (pier seeds 1-3: F 0.893 -> 0.725), while on the open sea it gains 0.007.
  bool enabled = false;
  double max_gap_m = 3.0;             ///< widest gap bridged, metres at A's nearest depth, (0, 100]
  double forward_margin_m = 0.5;      ///< forward extents overlap when grown by this, metres, [0, 100]
  double min_row_overlap = 0.5;       ///< shared rows, share of the shorter box's height, (0, 1]
  double max_farther_share = 0.2;     ///< share of the gap's pixels matched farther than both, [0, 1)
  double min_unmatched_share = 0.4;   ///< share of the gap's pixels unmatched, [0, 1]
  /// Also join across a gap hidden by a nearer surface (header), whether or not `enabled`.
  bool occluded_gaps = true;
  double min_occluded_share = 0.5;    ///< occluded_gaps: share of the gap's pixels matched nearer, (0, 1]
  /// occluded_gaps: an unmatched gap pixel inside the box of a kept obstacle nearer than both counts as
  /// hidden too (the plain body of a buoy in front, which the matcher left unmatched)
  bool occluder_boxes = true;
  double min_occluder_cover = 0.8;    ///< ... when those boxes cover at least this share of the gap, (0, 1]

  bool runs() const { return enabled || occluded_gaps; }  ///< either rule is on
};

void validate(const BridgeOptions& options);  ///< throws std::invalid_argument naming the field

struct BridgeResult {
  std::vector<int> joined_into;  ///< per obstacle: the obstacle whose box took its box, or -1
  /// per obstacle joined: its gap's share of unmatched pixels and of pixels matched farther than both
  std::vector<double> gap_unmatched, gap_farther, gap_nearer;
  int joined = 0;
};

/// Joins boxes across gaps not seen through in `boxes` (one per obstacle): widens the taking box,
/// clears boxes.kept for the taken one. depth_spread_per_m2 is sigma_d / (f b), tolerance_m the support
/// test's see_through_tolerance_m.
BridgeResult bridge_unmatched_gaps(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                   double depth_spread_per_m2, double tolerance_m, const BridgeOptions& options,
                                   BoxResult& boxes);

}  // namespace tidewatch::surface
