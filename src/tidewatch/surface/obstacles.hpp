#pragma once
// Objects from the thresholded density grid (Algorithm 1 steps 10-11: FloodFill, MeanMinMax).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/core/point_cloud.hpp"
#include "tidewatch/surface/unseen_base.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

/// Labels of the 3D flood fill: `cells` lists the marked cells in ascending linear order and
/// `cell_labels` their component, 1..count, numbered in the order of each component's first cell in
/// memory order (x fastest, then y, then z). label_of() gives 0 for unmarked cells. `dense` is a per-cell
/// label array kept between calls and cleared only where the previous fill wrote (clearing a whole grid
/// every frame would cost more than the fill itself); reuse one FloodFillResult from frame to frame.
struct FloodFillResult {
  std::vector<long> cells;
  std::vector<std::uint32_t> cell_labels;
  std::vector<std::uint32_t> dense;
  int count = 0;

  std::uint32_t label_of(long cell) const {
    return cell >= 0 && static_cast<std::size_t>(cell) < dense.size() ? dense[static_cast<std::size_t>(cell)] : 0u;
  }
};

/// Connected components of `mask` (1 = marked) with 6 (faces) or 26 (faces, edges, corners) connectivity.
/// Throws std::invalid_argument for another connectivity or a size mismatch.
FloodFillResult flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity);
/// Same, reusing `out`'s buffers. `marked`, when given, lists exactly the cells with mask 1 in ascending
/// order (DensityResult::marked), which saves scanning the whole mask for them.
void flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity,
                FloodFillResult& out, const std::vector<long>* marked = nullptr);

struct ObstacleOptions {
  int connectivity = 26;  ///< flood-fill neighbourhood: 6 or 26
  int min_points = 10;    ///< objects with fewer member points are dropped, [1, 10^7]
  /// Objects float on the water: an object whose lowest member point is higher than this above the
  /// water is dropped as a false stereo match (not in the paper; its Fig. 2 failure: a reflection or glint
  /// matched with k times the water's disparity is reconstructed at Z / k along the ray, i.e. at height
  /// h (1 - 1/k) -- 0.42 m for k = 2.5, h = 0.7 m -- with nothing below it). Metres; 0 = off, [0, 100].
  double max_base_height_m = 0.25;
  /// Components whose plane-frame boxes are closer than this on every axis are one object (not in the
  /// paper): where an object's parts differ in depth (a boat's hull and its set-back cabin) the seam
  /// between them can miss the required density and split the object; without merging, the upper part
  /// would then also be dropped as floating. Metres; 0 = off, [0, 10].
  double merge_gap_m = 0.3;
  /// Support test (not in the paper): an obstacle stands in the water, so the rays passing just below
  /// its lowest point -- through the window between the water and that point at the obstacle's far side,
  /// within its bearing interval -- end on the obstacle itself (its part within epsilon of the water).
  /// When more than this share of the cloud points on those rays lie beyond the obstacle (farther than
  /// its far side plus see_through_tolerance), the water is seen behind where its foot should be: it
  /// floats, a false stereo match (a reflection or glint patch matched with k times the water's
  /// disparity). 1 = off, [0, 1].
  double max_see_through = 0.15;
  /// Decision needs at least this many points on the window rays (else the object is kept), [1, 10^6].
  int min_see_through_rays = 10;
  /// "Beyond" margin: tolerance_m + 3 dz(Z), dz the stereo depth spread at the far side's range, metres.
  double see_through_tolerance_m = 0.1;
  /// The support test's sample of the cloud (also the local water level's): every k-th point, k chosen
  /// to draw about this many, [1000, 10^7].
  int support_sample_points = 30000;
  /// Hidden base (not in the paper; stereo input only, see unseen_base.hpp): an object above
  /// max_base_height_m is kept, with its base set on the water, when at least this share of that
  /// window was matched nearer than the object's near side (by see_through_tolerance_m + 3 dz(Z)): a
  /// nearer obstacle hides its base. 0 = off, [0, 1].
  double min_hidden_below = 0.5;
  /// The window must cover at least this many matchable pixels (else the object is dropped as floating).
  int min_window_px = 200;
  /// Slope test (not in the paper): an obstacle's surface facing the camera is steep; a component whose
  /// points rise away from the camera as a gentle ramp -- fitted rise angle (RiseFit) below this, with
  /// forward and height correlated at least min_rise_correlation over at least min_rise_height_m of
  /// height -- is a patch of falsely matched water (a reflection matched with a disparity that falls
  /// from k times the water's at the obstacle's waterline towards the water's own below it). Only
  /// components wholly below the camera are tested: a match with more than the water's disparity lies
  /// between the camera and the water, at height h (1 - 1/k) < h, so anything higher is not one. Tested
  /// per flood-fill component, before merging, like the support test. Degrees; 0 = off, [0, 90).
  double min_rise_angle_deg = 18.0;
  /// The slope test's other side: a component wholly below the camera that comes steadily nearer the
  /// camera as it rises (fitted rise angle above this, correlation at most -min_rise_correlation) is
  /// dropped too. A solid body overhanging towards the camera carries material above and behind that
  /// face, whose top a camera higher than the whole component sees, and which would then be part of the
  /// component and break the correlation; a steady overhang with nothing on top is a false match (a
  /// reflection whose patch is short against its depth below the horizon). Degrees; 180 = off,
  /// (90, 180].
  double max_rise_angle_deg = 120.0;
  /// A ramp rises (or an overhang leans) steadily: forward and height correlate at least this much in
  /// magnitude (a low deck behind a steep front, or an upright face spread along the rays by depth noise,
  /// correlates less), [0, 1].
  double min_rise_correlation = 0.8;
  /// Components with less height between their lowest and highest point are not tested (their fit is
  /// ill-conditioned). Metres, [0, 100].
  double min_rise_height_m = 0.1;
  /// A component that passes is also tested in vertical slices this wide across its bearing, and the
  /// slices that fail are removed from it: a false patch that touches a real obstacle in 3D (a boat's
  /// reflection reconstructed at a buoy's range) is one flood-fill component with it. Each slice is
  /// tested like a component (at least min_points points, min_rise_height_m of height, below the camera).
  /// Metres; 0 = whole components only, [0, 100].
  double rise_slice_m = 0.2;
};

/// The slope test's fit: forward (along the bearing of the points' mean, atan2(lateral, forward)) against
/// height by least squares over a component's plane-frame points.
struct RiseFit {
  double run_per_rise = 0.0;  ///< d forward / d height, m/m: 0 upright, > 0 top farther, < 0 top nearer
  double correlation = 0.0;   ///< of forward and height, [-1, 1]; 0 when either does not vary
  /// atan2(1, run_per_rise) in degrees, (0, 180): 90 upright, below 90 rising away from the camera.
  double angle_deg = 90.0;
  bool fitted = false;  ///< false: not computed (the object was not given the slope test)
};

/// Sums of a component's plane-frame points and of their products, from which RiseFit follows for any
/// bearing (the forward axis of the view frame is linear in lateral and forward). Sums of merged
/// components add.
struct RiseMoments {
  double n = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  ///< lateral, forward, height
  double xx = 0.0, xy = 0.0, yy = 0.0, xz = 0.0, yz = 0.0, zz = 0.0;

  void add(const Eigen::Vector3f& q) {
    const double x = q.x(), y = q.y(), z = q.z();
    n += 1.0;
    sum += Eigen::Vector3d(x, y, z);
    xx += x * x;
    xy += x * y;
    yy += y * y;
    xz += x * z;
    yz += y * z;
    zz += z * z;
  }
  RiseMoments& operator+=(const RiseMoments& o);
  /// The fit along the bearing of the mean (RiseFit{} for fewer than 2 points).
  RiseFit fit() const;
};

/// The support test's numbers for one object.
struct SeeThrough {
  int rays = 0;     ///< points on the window rays
  int beyond = 0;   ///< of which beyond the object's far side
  double fraction() const { return rays > 0 ? static_cast<double>(beyond) / rays : 0.0; }
};

/// Counts `plane_points` (plane frame: lateral, forward, height; any subset of the whole cloud) on the
/// window rays of an object: for a camera at height camera_height_m above the frame origin, a point q
/// (forward > 0) is on a window ray when its bearing (as lateral / forward) is within [tan_lo, tan_hi]
/// and the ray from the camera through q crosses the plane forward = far_m (the object's far side) at a
/// height in [0, low_m] (low_m: the object's lowest point); it is beyond when q's forward > far_m + beyond_m.
/// Bearings rather than lateral extents: stereo depth noise spreads an off-axis object's points along
/// the rays, which widens its lateral extent but not its bearing interval.
SeeThrough see_through(double tan_lo, double tan_hi, double far_m, double low_m,
                       const std::vector<Eigen::Vector3f>& plane_points, double camera_height_m, double beyond_m);
/// Same over the points [begin, end).
SeeThrough see_through(double tan_lo, double tan_hi, double far_m, double low_m, const Eigen::Vector3f* begin,
                       const Eigen::Vector3f* end, double camera_height_m, double beyond_m);

/// Plane frame -> view frame of bearing b (atan2(lateral, forward)): a turn about the up axis, so the
/// height (z) is the same in both.
Eigen::Matrix3d view_from_plane(double bearing_rad);

/// The view-frame lateral of plane-frame (x, y) for a bearing with cosine cb and sine sb (the first row
/// of view_from_plane), in float or double.
template <typename T>
inline T view_lateral(T x, T y, T cb, T sb) {
  return cb * x - sb * y;
}

/// Grows the view-frame lateral and forward extents [lo, hi] to plane-frame point q turned by the bearing
/// whose cosine and sine are cb, sb (what view_from_plane does to lateral and forward); heights untouched.
inline void grow_view_extents(const Eigen::Vector3d& q, double cb, double sb, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  const double vx = view_lateral(q.x(), q.y(), cb, sb), vy = sb * q.x() + cb * q.y();
  lo.x() = std::min(lo.x(), vx);
  hi.x() = std::max(hi.x(), vx);
  lo.y() = std::min(lo.y(), vy);
  hi.y() = std::max(hi.y(), vy);
}

/// One obstacle (the paper's MeanMinMax output).
struct Obstacle {
  std::vector<int> members;               ///< indices into the above-water cloud given to extract_obstacles
  std::vector<Point3f> member_points;     ///< their camera-frame coordinates (for the depth fingerprint)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();       ///< mean of the members, camera frame, m
  Eigen::Vector3d min_camera = Eigen::Vector3d::Zero();   ///< per-axis min/max, camera frame, m
  Eigen::Vector3d max_camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_plane = Eigen::Vector3d::Zero();    ///< per-axis min/max in the plane frame
  Eigen::Vector3d max_plane = Eigen::Vector3d::Zero();    ///<   (lateral, forward, height), m
  /// The cuboid used for the image box: extents in the plane frame turned about the up axis by
  /// view_bearing_rad (the bearing of the centre, atan2(lateral, forward)), so that its forward axis is
  /// the viewing direction. Stereo depth noise stretches an obstacle along the viewing ray; in this frame
  /// the stretch stays in the forward extent instead of widening the lateral one.
  double view_bearing_rad = 0.0;
  Eigen::Vector3d min_view = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_view = Eigen::Vector3d::Zero();
  int point_count = 0;
  double range_m = 0.0;         ///< distance from the camera to the nearest member point
  double centre_range_m = 0.0;  ///< distance from the camera to the centre
  int voxels = 0;               ///< marked cells of the object
  SeeThrough support;           ///< the support test's counts (summed over merged components; 0 = not run)
  /// The slope test's fit over all members (after merging); fitted only when every merged component was
  /// tested (wholly below the camera, at least min_rise_height_m of height).
  RiseFit rise;
  /// The object floated above max_base_height_m over a window matched nearer than it
  /// (ObstacleOptions::min_hidden_below): min_plane.z and min_view.z were set to 0; not widened.
  bool base_hidden = false;

  /// The 8 corners of the view-frame cuboid [lo, hi] (see min_view), in the camera frame.
  std::array<Eigen::Vector3d, 8> view_cuboid_corners(const PlaneFrame& frame, const Eigen::Vector3d& lo,
                                                     const Eigen::Vector3d& hi) const;
  std::array<Eigen::Vector3d, 8> view_cuboid_corners(const PlaneFrame& frame) const {
    return view_cuboid_corners(frame, min_view, max_view);
  }
};

struct ObstacleResult {
  std::vector<Obstacle> obstacles;  ///< sorted by range_m ascending
  int components = 0;               ///< flood-fill components before min_points
  int rejected_small = 0;           ///< components with fewer than min_points points
  int rejected_floating = 0;        ///< components above max_base_height_m
  int rejected_see_through = 0;     ///< components failing the support test (max_see_through)
  int rejected_slope = 0;           ///< components failing the slope test (min/max_rise_angle_deg)
  int slope_slices = 0;             ///< slices removed from components by the slope test (rise_slice_m)
  int kept_hidden_base = 0;         ///< components above max_base_height_m kept by min_hidden_below
  int merged = 0;                   ///< components merged into another (merge_gap_m)
};

/// What the support test needs besides the options.
struct SupportInput {
  /// Plane-frame subsample of the whole cloud (forward > 0.05 m), grouped into bins of lateral / forward
  /// (the tangent of the bearing): bin b holds points [bin_start[b], bin_start[b+1]) and tangents in
  /// [tangent_min + b w, tangent_min + (b+1) w), w = bin_width. A component reads only the bins of its
  /// bearing interval. Without bins (bin_start empty) all points are read.
  const std::vector<Eigen::Vector3f>* plane_points = nullptr;
  std::vector<std::uint32_t> bin_start;
  float tangent_min = 0.0f, bin_width = 1.0f;
  float bins_per_tangent = 1.0f;  ///< 1 / bin_width

  /// The bin of a tangent, clamped to the bins (0 for NaN): the one rule that both the grouping and the
  /// lookups use, so a point whose tangent lies in [t0, t1] is in the bins bin_of(t0)..bin_of(t1).
  std::size_t bin_of(float tangent) const {
    const std::size_t bins = bin_start.size() > 1 ? bin_start.size() - 1 : 1;
    const float b = (tangent - tangent_min) * bins_per_tangent;
    if (!(b > 0.0f)) return 0;
    // Through int (b < bins <= 2^24 here): float -> unsigned 64-bit costs a branch and a fix-up on x86.
    return b >= static_cast<float>(bins - 1) ? bins - 1 : static_cast<std::size_t>(static_cast<int>(b));
  }
  double camera_height_m = 0.7;  ///< the plane's offset
  /// The local water level ahead (water_level.hpp), or null: the floating rule (max_base_height_m)
  /// measures an object's base above the water's level at its near side, not above the plane.
  const WaterLevelResult* water_level = nullptr;
  /// dz(Z) = depth_spread_per_m2 * Z^2 (sigma_d / (f b)); 0 for LIDAR.
  double depth_spread_per_m2 = 0.0;
  /// Stereo input: where the matcher found a disparity (the hidden-base rule); null for other clouds.
  const MatchedMask* matched = nullptr;
};

/// Groups a plane-frame sample into `bins` (1..256) bins of tangent (lateral / forward, `tangents[i]` for
/// `points[i]`) spanning the sample's tangents: sets support.bin_start, tangent_min, bin_width and
/// bins_per_tangent, and fills `binned` with the points bin by bin (a permutation of `points`; within a bin
/// in no particular order, which the support test, a count, does not see). `scratch` keeps memory
/// between calls. The caller sets support.plane_points = &binned.
void bin_support_sample(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& tangents, std::size_t bins,
                        SupportInput& support, std::vector<Eigen::Vector3f>& binned, std::vector<std::uint8_t>& scratch);

/// Groups the above-water points by the flood-fill label of their cell and computes per-object statistics.
/// `points` and `grid.point_cell` must correspond (the points voxelised into `grid`). Each flood-fill
/// component is given the slope test and, with `support` (and options.max_see_through < 1), the support
/// test before merging (see ObstacleOptions): a false match next to a real obstacle is dropped, not merged.
ObstacleResult extract_obstacles(const std::vector<Point3f>& points, const VoxelGrid& grid,
                                 const DensityResult& density, const PlaneFrame& frame,
                                 const ObstacleOptions& options, FloodFillResult* workspace = nullptr,
                                 const SupportInput* support = nullptr);

}  // namespace tidewatch::surface
