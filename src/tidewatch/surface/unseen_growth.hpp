#pragma once
// Widening obstacles over their unmatched bodies (not in the paper; stereo input only).
//
// An object kept by the unseen-base rule (ObstacleOptions::max_seen_below, unseen_base.hpp) is often
// only the matched part of something wider: the cabin of a boat whose plain hull the matcher did not
// see. Its image box would then cover the cabin only. This stage reads, in the rows of the window below
// the object, where the unmatched region ends on either side (unmatched_span) and widens the object's
// lateral extent to there.
#include <opencv2/core.hpp>

#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/unseen_base.hpp"

namespace tidewatch::surface {

/// Widens the base_unseen obstacles, nearest first (`obstacles` sorted by range, as extract_obstacles
/// returns them). For each, the walks of unmatched_span go at most max_growth_m (at the near side's
/// forward distance, in pixels) and stop at the image boxes of the nearer obstacles (projected as
/// project_obstacles does with `boxes` and `water_level`), which hide what lies behind them. The sides found are the
/// pixel rays at the window's bottom row; they widen the lateral extents only, min/max_plane.x at the
/// near side's forward distance and min/max_view.x at the view cuboid's near face (so the box's side
/// falls on the found column), each by at most max_growth_m. Returns how many obstacles were widened.
/// max_growth_m <= 0 does nothing.
int grow_unseen_bodies(std::vector<Obstacle>& obstacles, const PlaneFrame& frame, const MatchedMask& mask,
                       double max_growth_m, const BoxOptions& boxes,
                       const WaterLevelResult* water_level = nullptr);

}  // namespace tidewatch::surface
