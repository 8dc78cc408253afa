#pragma once
// The skirt test (not in the paper; stereo with a colour left image): a reflection patch that the flood
// fill joined to an obstacle's side is cut off it.
//
// A farther obstacle's reflection matched at k times the water's disparity is reconstructed as a low
// patch 0.2-0.4 m above the water (obstacles.hpp, max_base_height_m). Where such a patch lies beside a
// nearer obstacle, at about its depth, the flood fill makes one object of the two, and the obstacle's box
// takes the patch's width. Example: open seed 73, a spar buoy 4.6 m away and 110 px wide was boxed 292 px
// wide over the reflection of a boat 15 m away that lies on both sides of it (docs/surface.md, "Skirts").
// The mirror test (reflection_test.hpp) judges whole obstacles, so it keeps the buoy and the patch with it.
//
// The stage runs on the objects of the flood fill, before the growth stages. An object at least
// min_object_height_m tall (its highest member above the local water level at its near side) is cut into
// vertical slices slice_m wide across its viewing direction (the view frame's lateral axis,
// Obstacle::min_view). A slice is low when its highest member is at most max_skirt_height_m above that
// level and at most max_height_fraction of the object's height (an empty slice is low). At each end of the
// object, the run of low slices up to the first one that is not is a skirt, when it spans at least
// min_skirt_width_m and holds at least min_skirt_points members; an object that is low all across has no
// skirt. Each skirt is put to the mirror test on its own: an obstacle of its members, with its own image
// box, judged against the other objects' boxes (and the image strip above it), its own object left out.
// A skirt judged a reflection is removed from its object, whose centre, extents and ranges are then
// computed again from the members left (Obstacle::voxels, support and rise stay as they were). A skirt
// that is not a reflection stays: the low ends of a kayak with its paddler between them, a swimmer
// beside a buoy.
//
// Objects whose base was set on the water (base_hidden) are left as they are.
#include <Eigen/Core>

#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/reflection_test.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

struct SkirtOptions {
  bool enabled = true;               ///< run the test (stereo input with a colour left image, mirror test on)
  double min_object_height_m = 0.6;  ///< only objects at least this tall have skirts, m, [0, 100]
  double slice_m = 0.1;              ///< slice width across the viewing direction, m, (0, 10]
  double max_skirt_height_m = 0.4;   ///< a low slice's highest member at most this above the water, m, (0, 100]
  double max_height_fraction = 0.4;  ///< ... and at most this share of the object's height, (0, 1]
  double min_skirt_width_m = 0.15;   ///< a skirt spans at least this, m, [0, 100]
  int min_skirt_points = 10;         ///< ... and holds at least this many members, [1, 10^7]
};

void validate(const SkirtOptions& options);  ///< throws std::invalid_argument naming the field

struct SkirtResult {
  int found = 0;    ///< skirts put to the mirror test
  int dropped = 0;  ///< skirts judged reflections and cut off their objects
};

/// What the test needs of the frame besides the objects and the options.
struct SkirtInput {
  const PlaneFrame* frame = nullptr;
  Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();  ///< rectified left projection
  int image_width = 0, image_height = 0;
  double camera_height_m = 0.7;                   ///< the plane's offset (the mirror test's)
  const WaterLevelResult* water_level = nullptr;  ///< may be null (level 0)
  const LeftImage* left = nullptr;                ///< null or grey: nothing is done
  BoxOptions boxes;                               ///< how the image boxes are projected
  ReflectionOptions reflections;                  ///< the mirror test's options
};

/// The members of an object's low slices at each of its ends: [0] the left (least lateral), [1] the
/// right; empty when that end has no skirt (see the header). Indices into obstacle.members.
struct SkirtMembers {
  std::vector<int> side[2];
};
SkirtMembers find_skirts(const Obstacle& obstacle, const PlaneFrame& frame, const WaterLevelResult* water_level,
                         const SkirtOptions& options);

/// Centre, camera-, plane- and view-frame extents, view bearing, point count and ranges of `obstacle`
/// computed again from its member points (what extract_obstacles computes for an object whose base is
/// not set on the water).
void summarise_members(Obstacle& obstacle, const PlaneFrame& frame);

/// Runs the test on `obstacles` (which it updates). Nothing is done when disabled, without a frame or a
/// colour image, or when the mirror test is off.
SkirtResult cut_reflected_skirts(std::vector<Obstacle>& obstacles, const SkirtInput& input, const SkirtOptions& options);

}  // namespace tidewatch::surface
