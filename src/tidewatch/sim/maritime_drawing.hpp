#pragma once
// Drawing the maritime stereo frames (internal to src/tidewatch/sim): the screen-space decals of
// reflections and glints (false stereo matches: drawn in the right view with a disparity k times the
// water's), shared by the renderer and its ground truth.
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "tidewatch/sim/maritime_renderer.hpp"

namespace tidewatch::sim::maritime {

/// A reflection or glint decal, in left-image coordinates.
struct Decal {
  double cx, cy, rx, ry;  // left image
  double disparity_top_px, disparity_bottom_px;  // right-view shift at the top / bottom edge (linear between)
  cv::Vec3d colour;
  double strength;
  std::uint32_t seed;
  bool glint;
};

/// Reflection and glint decals of a frame, in left-image coordinates; their boxes go to `boxes`/`kinds`.
std::vector<Decal> make_decals(const MaritimeRenderer& r, int index, const std::vector<MaritimeObstacleTruth>& obstacles,
                               std::vector<cv::Rect2d>* boxes, std::vector<std::string>* kinds);

}  // namespace tidewatch::sim::maritime
