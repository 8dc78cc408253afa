#pragma once
// Point density of the above-water cloud (Algorithm 1 steps 8-9: PDEstimation, Threshold).
//
// The above-water points are counted in a bounded dense voxel grid in the plane frame (plane_frame.hpp),
// covering only the bounding box of those points (clipped to the range and height limits). The count grid
// is filtered with a k x k x k box by three separable running sums (x, then y, then z), k odd and sized
// from the minimum obstacle size s: k = s / voxel_size_m rounded to the nearest integer, then up to the next
// odd number (s = 0.2 m, voxel 0.1 m -> k = 3, a 0.3 m box). A voxel is kept when its box sum reaches the required density at its range Z:
//
//   expected(Z) = (f s / Z)^2 * min(1, L / (2 dz(Z))),   dz(Z) = Z^2 sigma_d / (f b),   L = k * voxel
//   required(Z) = max(min_required_points, required_fraction * expected(Z) * point_fraction * thin(Z))
//
// (f s / Z)^2 is the number of pixels (= stereo points) a minimum-size obstacle of side s covers at range Z
// with focal length f; dz is the depth spread of those points for a disparity noise sigma_d and baseline b,
// of which a box of depth L sees about L / (2 dz). For a LIDAR set f = 1 / angular resolution (rad) and
// sigma_d = 0. point_fraction is the share of points kept when the cloud was subsampled. Z is the distance
// of the voxel centre from the camera. See docs/surface.md.
//
// Thinning (not in the paper): a camera's (or a LIDAR's) points per square metre of surface fall as
// 1 / Z^2, so a near obstacle brings far more points than its density test needs -- a boat 3 m away
// 100 000 of them. Thinned with Z0 > 0, the points nearer than Z0 are cut to the density at Z0 before
// they are voxelised: a point at range Z is kept with probability thin(Z) = min(1, (Z / Z0)^2),
// deterministically by its index in the cloud (thinning_keeps). The counts a voxel's box can expect
// scale by thin(Z), so with thin_within_m = Z0 required(Z) is scaled by the same thin(Z): the test asks
// the same share of them, and only its sampling noise changes, where expected(Z) is large. Whoever
// thins sets thin_within_m (SurfaceDetector does both, with Z0 = thinning_range_m of
// AboveSurfaceOptions::thin_face_points: 500 points, 8.35 m for the 1278 px camera, f = 933 px).
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/core/point_cloud.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

struct DensityOptions {
  double voxel_size_m = 0.1;          ///< voxel edge, metres, [0.01, 5]
  double min_obstacle_size_m = 0.2;   ///< s: smallest obstacle to detect (paper: 20 cm), [0.01, 20]
  double required_fraction = 0.25;    ///< share of expected(Z) required, [0, 10]
  int min_required_points = 4;        ///< floor of required(Z), points, [1, 100000]
  double focal_px = 700.0;            ///< f, pixels (stereo: taken from the calibration), [1, 1e6]
  double baseline_m = 0.2;            ///< b, metres (stereo: from the calibration), [0.001, 100]
  double disparity_noise_px = 0.5;    ///< sigma_d, pixels; 0 = no depth spread (LIDAR), [0, 10]
  double max_height_m = 3.0;          ///< points higher above the water are not voxelised, metres, (0, 100]
  double max_range_m = 20.0;          ///< grid extent: |lateral|, forward <= this, metres, (0, 1000]
  long max_grid_cells = 16L * 1024 * 1024;  ///< a larger bounding box is an error (raise voxel_size_m)
  /// Z0 the voxelised points were thinned with (header; thinning_keeps), which scales required(Z);
  /// 0 = not thinned, metres, finite and >= 0. SurfaceDetector thins in step 7 (AboveSurfaceOptions).
  double thin_within_m = 0.0;
};

void validate(const DensityOptions& options);

/// Box side in voxels (odd) for the options.
int box_size_voxels(const DensityOptions& options);

/// required(Z) of the header comment.
double required_density(const DensityOptions& options, double range_m, double point_fraction = 1.0);

/// The Z0 at which a minimum-size obstacle brings face_points points: (f s / Z0)^2 = face_points, so
/// Z0 = f s / sqrt(face_points); 0 when face_points is 0 (no thinning).
double thinning_range_m(const DensityOptions& options, double face_points);

/// thin(Z) of the header comment: min(1, (Z / thin_within_m)^2); 1 when thinning is off.
double thinning_share(const DensityOptions& options, double range_m);

/// Whether the thinning keeps the index-th point of a cloud, at squared range range2: range2 >=
/// thin_within2 u(index), where u(i) = frac(i (sqrt(5) - 1) / 2) in 24-bit fixed point (the golden-ratio
/// sequence: any run of consecutive indices -- neighbouring pixels of a stereo cloud -- keeps close to
/// the share thin(Z) of its points). thin_within2 = Z0^2; 0 keeps every point.
inline bool thinning_keeps(std::uint32_t index, float range2_m2, float thin_within2_m2) {
  const auto u24 = static_cast<std::int32_t>((index * 2654435769u) >> 8);
  return range2_m2 >= thin_within2_m2 * (static_cast<float>(u24) * (1.0f / 16777216.0f));
}

/// A half-open x-range [begin, end) of one (y, z) row of a grid; begin >= end is an empty row.
struct RowSpan {
  int begin = 0;
  int end = 0;
  bool empty() const { return begin >= end; }
};

struct VoxelGrid {
  std::array<int, 3> dims{0, 0, 0};           ///< cells along lateral, forward, up
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< plane-frame position of cell (0,0,0)'s min corner
  double voxel_size_m = 0.1;
  std::vector<std::uint16_t> counts;          ///< points per cell (saturating at 65535), x fastest
  std::vector<std::int32_t> point_cell;       ///< per input point: linear cell index, or -1 if outside
  std::vector<Eigen::Vector3f> plane_points;  ///< per input point: plane-frame coordinates (float)
  /// Per (y, z) row (index z * dims[1] + y): the x-range holding every non-zero count of that row.
  std::vector<RowSpan> row_spans;

  long cells() const { return static_cast<long>(dims[0]) * dims[1] * dims[2]; }
  long index(int x, int y, int z) const { return (static_cast<long>(z) * dims[1] + y) * dims[0] + x; }
  /// Plane-frame centre of a cell.
  Eigen::Vector3d cell_centre(int x, int y, int z) const {
    return origin + voxel_size_m * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
  }
};

/// Counts `points` (camera frame, all above the water) in the plane-frame grid. Reuses `grid`'s buffers:
/// the counts are cleared in the cells the previous call filled (not as a whole), so keep one grid per
/// stream and do not edit `counts` between calls.
void voxelise(const std::vector<Point3f>& points, const PlaneFrame& frame, const DensityOptions& options,
              VoxelGrid& grid);

/// voxelise with the local water level's second cut (water_level.hpp) folded into its pass to the plane
/// frame: the points `cut` does not keep are first dropped from `points` (in place, order kept), then the
/// rest are counted as voxelise counts them. One pass over the points instead of two. The points from
/// index `uncut_from` on are kept whatever the cut (points added below it on purpose: upright_points.hpp).
void voxelise_above(std::vector<Point3f>& points, const WaterLevelCut& cut, const PlaneFrame& frame,
                    const DensityOptions& options, VoxelGrid& grid,
                    std::size_t uncut_from = std::numeric_limits<std::size_t>::max());

/// Box sums of side k (odd) by separable running sums; out[i] = sum of counts in the k^3 box centred on
/// cell i, clipped at the grid border and saturated at 65535. `tmp` and `out` are reused buffers.
void box_filter(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& dims, int k,
                std::vector<std::uint16_t>& out, std::vector<std::uint16_t>& tmp);

/// The same box sums, computed only where they can be non-zero. `spans` gives, per (y, z) row, an x-range
/// holding every non-zero count (VoxelGrid::row_spans). The three running sums then touch only the rows'
/// spans, grown by k / 2 along each axis in turn, so the cost follows the occupied part of the grid, not
/// its bounding box (a 20 m scene with a few buoys fills well under 1 % of it). On return `out_spans`
/// holds, per row, an x-range that contains every non-zero box sum of that row; `out` equals box_filter's
/// result inside those ranges and is left unspecified (not cleared) outside them.
void box_filter_spans(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& dims, int k,
                      const std::vector<RowSpan>& spans, std::vector<std::uint16_t>& out,
                      std::vector<RowSpan>& out_spans, std::vector<std::uint16_t>& tmp);

/// Reuse one DensityResult from frame to frame: the mask is cleared where the previous frame marked it,
/// not as a whole.
struct DensityResult {
  std::vector<std::uint16_t> density;  ///< box sums per cell, meaningful inside `spans` only (see box_filter_spans)
  std::vector<RowSpan> spans;          ///< per (y, z) row: the x-range outside which every box sum is 0
  std::vector<std::uint8_t> mask;      ///< 1 = dense enough (obstacle voxel), Algorithm 1 "3Dblobs"; dense, exact
  std::vector<long> marked;            ///< the cells with mask 1, in increasing index order
  int box_voxels = 0;                  ///< k
  long marked_cells = 0;
};

/// Box filter + range-dependent threshold: mask = density >= required(range of the cell centre). As in the
/// paper's 3D convolution, empty cells next to dense ones can be marked too (they join nearby fragments).
void threshold_density(const VoxelGrid& grid, const PlaneFrame& frame, const DensityOptions& options,
                       double point_fraction, DensityResult& result, std::vector<std::uint16_t>& tmp);

}  // namespace tidewatch::surface
