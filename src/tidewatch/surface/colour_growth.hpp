#pragma once
// Colour growth (not in the paper; stereo with a colour left image): a kept box widened sideways over
// the unmatched pixels of its obstacle's colour.
//
// Block matching leaves the plain, shaded body of an obstacle unmatched (a dark red buoy 4 m away is
// matched only along its edge against the water), so its points, and its cuboid, cover a part of it.
// The pixels the matcher left beside the box still have the obstacle's colour. Each kept box is walked
// outwards, a column at a time, from its left and its right edge; a column joins the box when, over the
// lower half of the box's rows (the hull or body against the water, not the sky behind a cabin), at
// least min_column_share (0.2) of its pixels are unmatched and of the obstacle's colour: closer to it than
// colour_margin times its contrast with the water, |c - A| < colour_margin |A - W|. The walk stops at
// the first column that does not join, at another kept box, at the image border, or after
// max_growth_widths box widths. A is the mean colour of the obstacle's members in the lower half of its
// box; W the per-channel median of the matched pixels in the same rows beside the box (those of other
// kept boxes excluded), up to the walk's reach and one box width more on each side, at most 64 columns. A box whose
// contrast |A - W| is under min_contrast, or with fewer than 8 water pixels, is left as it is. Only the
// image box grows; the obstacle's 3D extents stay as measured.
#include <Eigen/Core>

#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/reflection_test.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace tidewatch::surface {

struct ColourGrowthOptions {
  bool enabled = true;
  double max_growth_widths = 2.0;  ///< at most this many box widths on each side, (0, 100]
  double min_column_share = 0.2;   ///< share of a column's rows (lower half of the box) to join, (0, 1]
  double colour_margin = 0.5;      ///< a pixel is the obstacle's when |c - A| < this x |A - W|, (0, 1]
  double min_contrast = 0.08;      ///< |A - W| below this: the box is left as it is, 0-1 colour units
};

void validate(const ColourGrowthOptions& options);  ///< throws std::invalid_argument naming the field

struct ColourGrowthResult {
  int grown = 0;              ///< boxes widened on at least one side
  std::vector<int> left_px;   ///< per obstacle: columns added on the left (0 for boxes not kept)
  std::vector<int> right_px;  ///< ... on the right
};

/// Widens the kept boxes of `boxes` (see the header). `mask` gives the matched pixels and P1; `left`
/// the colour image. Obstacles and boxes must have the same size.
ColourGrowthResult grow_boxes_by_colour(const std::vector<Obstacle>& obstacles, const MatchedMask& mask,
                                        const LeftImage& left, const ColourGrowthOptions& options, BoxResult& boxes);

}  // namespace tidewatch::surface
