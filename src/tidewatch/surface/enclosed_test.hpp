#pragma once
// The enclosure test (not in the paper; stereo input only): drop a kept box that is a patch of wrong
// disparities on a nearer obstacle's surface.
//
// Block matching on a large body (a boat's hull or cabin) finds a wrong disparity here and there, and a
// patch of such points is reconstructed along the body's own rays, farther than the body: it passes every
// test of a floating object (it can stand on the water behind the body, or float where the hidden-base
// rule keeps it) and its box lies inside the body's box. A real obstacle behind a nearer one is seen
// past it -- over its top, beside it, through a gap -- so some of what surrounds it in the image is
// farther than the body (the water or sky behind); a wrong-disparity patch is surrounded by the body.
//
// A kept box B is dropped when
//  - at least min_cover of its area lies inside the box of a kept obstacle A with more member points,
//    whose nearest point is nearer than B's (range_m), and
//  - the ring of pixels around B (its box grown by ring_px on each side, clipped to the image, less the
//    box) is matched on at least min_ring_matched of its pixels, and at least min_nearer_share of the
//    matched ones lie nearer than B's nearest camera depth by the support test's margin
//    (see_through_tolerance_m + 3 dz(Z), dz the stereo depth spread at B's depth).
// With too little of the ring matched the test is inconclusive and B is kept.
#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace tidewatch::surface {

struct EnclosedOptions {
  bool enabled = true;             ///< run the test (stereo input only)
  double min_cover = 0.9;          ///< share of B's box inside the nearer obstacle's box, (0, 1]
  int ring_px = 4;                 ///< ring width around B's box, px, [1, 1000]
  double min_ring_matched = 0.1;   ///< share of the ring's pixels matched, else inconclusive, [0, 1]
  double min_nearer_share = 0.85;  ///< share of the ring's matched pixels nearer than B, (0, 1]
};

void validate(const EnclosedOptions& options);  ///< throws std::invalid_argument naming the field

/// One box's reading (checked: B had an enclosing nearer obstacle and the ring was read).
struct EnclosedCheck {
  bool checked = false;
  int enclosing = -1;          ///< index of the enclosing obstacle A
  long ring_pixels = 0;        ///< pixels of the ring (clipped to the image)
  long ring_matched = 0;       ///< of which matched (any disparity, before the range limits)
  long ring_nearer = 0;        ///< of which matched nearer than B by the margin
  bool dropped = false;
};

struct EnclosedResult {
  std::vector<EnclosedCheck> checks;  ///< one per obstacle
  int dropped = 0;
};

/// Reads the rings and clears boxes.kept for the boxes dropped. depth_spread_per_m2 is sigma_d / (f b)
/// (dz(Z) = Z^2 times it); tolerance_m the support test's see_through_tolerance_m.
EnclosedResult drop_enclosed_fragments(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                       double depth_spread_per_m2, double tolerance_m, const EnclosedOptions& options,
                                       BoxResult& boxes);

}  // namespace tidewatch::surface
