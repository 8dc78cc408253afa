// Density grid (Algorithm 1 steps 8-9) against brute-force references.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "support/expect_error.hpp"
#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace ts = tidewatch::surface;

namespace {

std::vector<std::uint16_t> random_counts(const std::array<int, 3>& dims, double fill, int max_count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> c(1, max_count);
  std::vector<std::uint16_t> out(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0);
  for (auto& v : out) v = u(rng) < fill ? static_cast<std::uint16_t>(c(rng)) : 0;
  return out;
}

// Direct k^3 sum per cell, clipped at the border.
std::vector<std::uint16_t> brute_box(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& d, int k) {
  const int r = k / 2;
  std::vector<std::uint16_t> out(counts.size());
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x) {
        long sum = 0;
        for (int zz = z - r; zz <= z + r; ++zz)
          for (int yy = y - r; yy <= y + r; ++yy)
            for (int xx = x - r; xx <= x + r; ++xx) {
              if (xx < 0 || yy < 0 || zz < 0 || xx >= d[0] || yy >= d[1] || zz >= d[2]) continue;
              sum += counts[static_cast<std::size_t>((zz * d[1] + yy) * d[0] + xx)];
            }
        out[static_cast<std::size_t>((z * d[1] + y) * d[0] + x)] = static_cast<std::uint16_t>(std::min(sum, 65535L));
      }
  return out;
}

}  // namespace

class BoxFilterGrid : public ::testing::TestWithParam<std::tuple<int, int, int, int, double>> {};

TEST_P(BoxFilterGrid, MatchesDirectSum) {
  const auto [nx, ny, nz, k, fill] = GetParam();
  const std::array<int, 3> dims{nx, ny, nz};
  const auto counts = random_counts(dims, fill, 40, static_cast<unsigned>(nx * 131 + ny * 17 + nz + k));
  std::vector<std::uint16_t> out, tmp;
  ts::box_filter(counts, dims, k, out, tmp);
  EXPECT_EQ(out, brute_box(counts, dims, k));
}

INSTANTIATE_TEST_SUITE_P(Grid, BoxFilterGrid,
                         ::testing::Combine(::testing::Values(1, 7, 23), ::testing::Values(1, 5, 16),
                                            ::testing::Values(1, 4, 11), ::testing::Values(1, 3, 5, 9),
                                            ::testing::Values(0.05, 0.6)));

// Per (y, z) row: the x-range of its non-zero counts, grown by `slack` cells on each side (spans may be
// loose; they must only contain every non-zero).
std::vector<ts::RowSpan> spans_of(const std::vector<std::uint16_t>& counts, const std::array<int, 3>& d, int slack) {
  std::vector<ts::RowSpan> spans(static_cast<std::size_t>(d[1]) * d[2]);
  for (int row = 0; row < d[1] * d[2]; ++row) {
    int lo = d[0], hi = -1;
    for (int x = 0; x < d[0]; ++x)
      if (counts[static_cast<std::size_t>(row * d[0] + x)]) lo = std::min(lo, x), hi = std::max(hi, x);
    if (hi >= 0) spans[static_cast<std::size_t>(row)] = {std::max(0, lo - slack), std::min(d[0], hi + 1 + slack)};
  }
  return spans;
}

// Clumps of counts in an otherwise empty grid (the shape of an above-water cloud).
std::vector<std::uint16_t> clumped_counts(const std::array<int, 3>& d, int clumps, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint16_t> out(static_cast<std::size_t>(d[0]) * d[1] * d[2], 0);
  for (int c = 0; c < clumps; ++c) {
    const int cx = std::uniform_int_distribution<int>(0, d[0] - 1)(rng);
    const int cy = std::uniform_int_distribution<int>(0, d[1] - 1)(rng);
    const int cz = std::uniform_int_distribution<int>(0, d[2] - 1)(rng);
    for (int i = 0; i < 30; ++i) {
      const int x = std::clamp(cx + std::uniform_int_distribution<int>(-2, 2)(rng), 0, d[0] - 1);
      const int y = std::clamp(cy + std::uniform_int_distribution<int>(-2, 2)(rng), 0, d[1] - 1);
      const int z = std::clamp(cz + std::uniform_int_distribution<int>(-1, 1)(rng), 0, d[2] - 1);
      out[static_cast<std::size_t>((z * d[1] + y) * d[0] + x)] += static_cast<std::uint16_t>(1 + i % 7);
    }
  }
  return out;
}

// The span-restricted filter equals the direct sum inside its output spans, and the direct sum is zero
// outside them. The same buffers serve two different grids in turn (nothing stale may leak through).
class BoxFilterSpansGrid : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(BoxFilterSpansGrid, MatchesDirectSumInsideSpansAndZeroOutside) {
  const auto [k, slack, seed] = GetParam();
  std::vector<std::uint16_t> out, tmp;
  std::vector<ts::RowSpan> out_spans;
  const std::array<std::array<int, 3>, 3> grids{{{40, 23, 9}, {17, 31, 5}, {1, 6, 4}}};
  for (std::size_t g = 0; g < grids.size(); ++g) {
    const auto& d = grids[g];
    for (int variant = 0; variant < 2; ++variant) {
      const auto counts = variant == 0 ? clumped_counts(d, 4, static_cast<unsigned>(seed * 7 + static_cast<int>(g)))
                                       : random_counts(d, 0.3, 40, static_cast<unsigned>(seed + 100 * static_cast<int>(g)));
      ts::box_filter_spans(counts, d, k, spans_of(counts, d, slack), out, out_spans, tmp);
      const auto ref = brute_box(counts, d, k);
      ASSERT_EQ(out_spans.size(), static_cast<std::size_t>(d[1]) * d[2]);
      long checked = 0;
      for (int row = 0; row < d[1] * d[2]; ++row) {
        const ts::RowSpan sp = out_spans[static_cast<std::size_t>(row)];
        for (int x = 0; x < d[0]; ++x) {
          const std::size_t i = static_cast<std::size_t>(row * d[0] + x);
          if (x >= sp.begin && x < sp.end) {
            ASSERT_EQ(out[i], ref[i]) << "grid " << g << " row " << row << " x " << x;
            ++checked;
          } else {
            ASSERT_EQ(ref[i], 0) << "non-zero box sum outside the span: grid " << g << " row " << row << " x " << x;
          }
        }
      }
      EXPECT_GT(checked, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Grid, BoxFilterSpansGrid,
                         ::testing::Combine(::testing::Values(1, 3, 5, 9), ::testing::Values(0, 3),
                                            ::testing::Values(1, 2)));

TEST(BoxFilterSpans, SaturatesLikeTheDenseFilterAndChecksItsInput) {
  const std::array<int, 3> dims{3, 3, 3};
  std::vector<std::uint16_t> counts(27, 60000), out, tmp, dense, dense_tmp;
  std::vector<ts::RowSpan> out_spans;
  ts::box_filter_spans(counts, dims, 3, spans_of(counts, dims, 0), out, out_spans, tmp);
  ts::box_filter(counts, dims, 3, dense, dense_tmp);
  EXPECT_EQ(out, dense);
  EXPECT_THROW(ts::box_filter_spans(counts, dims, 4, spans_of(counts, dims, 0), out, out_spans, tmp), std::invalid_argument);
  EXPECT_THROW(ts::box_filter_spans(counts, dims, 3, {}, out, out_spans, tmp), std::invalid_argument);
  std::vector<ts::RowSpan> outside(9, ts::RowSpan{0, 4});
  EXPECT_THROW(ts::box_filter_spans(counts, dims, 3, outside, out, out_spans, tmp), std::invalid_argument);
}

TEST(BoxFilter, SaturatesAndRejectsEvenK) {
  const std::array<int, 3> dims{3, 3, 3};
  std::vector<std::uint16_t> counts(27, 60000), out, tmp;
  ts::box_filter(counts, dims, 3, out, tmp);
  EXPECT_EQ(out, brute_box(counts, dims, 3));  // the reference clamps the exact sum to 65535
  EXPECT_EQ(out[13], 65535);
  EXPECT_THROW(ts::box_filter(counts, dims, 2, out, tmp), std::invalid_argument);
}

TEST(RequiredDensity, FormulaByHand) {
  ts::DensityOptions o;
  o.focal_px = 700;
  o.min_obstacle_size_m = 0.2;
  o.voxel_size_m = 0.1;  // k = 3, L = 0.3 m
  o.baseline_m = 0.2;
  o.disparity_noise_px = 0.5;
  o.required_fraction = 0.25;
  o.min_required_points = 4;
  // Z = 5: pixels = (700*0.2/5)^2 = 784; dz = 25*0.5/140 = 0.0893; L/(2dz) = 1.68 -> 1; 0.25*784 = 196.
  EXPECT_NEAR(ts::required_density(o, 5.0), 196.0, 1e-9);
  // Z = 10: pixels 196; dz = 0.357; share 0.42; 0.25*196*0.42 = 20.58.
  EXPECT_NEAR(ts::required_density(o, 10.0), 0.25 * 196.0 * (0.3 / (2 * 100 * 0.5 / 140.0)), 1e-9);
  // Far away the floor applies.
  EXPECT_DOUBLE_EQ(ts::required_density(o, 60.0), 4.0);
  // Subsampled cloud: scaled by the kept share.
  EXPECT_NEAR(ts::required_density(o, 5.0, 0.5), 98.0, 1e-9);
  EXPECT_EQ(ts::box_size_voxels(o), 3);
  // Thinned within Z0 = 8 m: scaled by (Z / Z0)^2 nearer, unchanged beyond.
  o.thin_within_m = 8.0;
  EXPECT_NEAR(ts::thinning_share(o, 5.0), 25.0 / 64.0, 1e-12);
  EXPECT_NEAR(ts::required_density(o, 5.0), 196.0 * 25.0 / 64.0, 1e-9);
  EXPECT_NEAR(ts::required_density(o, 10.0), 0.25 * 196.0 * (0.3 / (2 * 100 * 0.5 / 140.0)), 1e-9);
  EXPECT_DOUBLE_EQ(ts::thinning_share(o, 9.0), 1.0);
  // Z0 for 500 face points: f s / sqrt(500) = 140 / 22.36.
  EXPECT_NEAR(ts::thinning_range_m(o, 500.0), 140.0 / std::sqrt(500.0), 1e-12);
  EXPECT_DOUBLE_EQ(ts::thinning_range_m(o, 0.0), 0.0);
  o.thin_within_m = 0.0;
  EXPECT_DOUBLE_EQ(ts::thinning_share(o, 0.5), 1.0);
  o.voxel_size_m = 0.05;  // 0.2/0.05 = 4 -> 5
  EXPECT_EQ(ts::box_size_voxels(o), 5);
}

// The thinning keeps the share thin(Z) of every run of consecutive points (neighbouring pixels of a
// stereo cloud), not only on average: over runs of 100 indices the count kept is within 3 of 100 share
// (a random keep would be off by up to 3 standard deviations, 15 at share 0.5).
TEST(Thinning, KeepsTheShareOfEveryRunOfPoints) {
  const float z0 = 8.0f;
  for (const double share : {0.05, 0.25, 0.5, 0.9}) {
    const auto range = static_cast<float>(z0 * std::sqrt(share));
    const float r2 = range * range;
    for (std::uint32_t start : {0u, 1u, 12345u, 999983u, 4000000000u}) {
      int kept = 0;
      for (std::uint32_t i = start; i < start + 100u; ++i) kept += ts::thinning_keeps(i, r2, z0 * z0) ? 1 : 0;
      EXPECT_NEAR(kept, 100.0 * share, 3.0) << "share " << share << " from " << start;
    }
  }
  // Beyond Z0 and without thinning every point is kept.
  for (std::uint32_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ts::thinning_keeps(i, 64.0f, 64.0f));
    ASSERT_TRUE(ts::thinning_keeps(i, 1.0f, 0.0f));
  }
  // A stereo cloud is in pixel order: in 10 x 10 pixel windows of 640 and 1278 px wide images the count
  // kept is within 6 of 100 share too (an independent random keep at share 0.5 has a standard deviation
  // of 5, and over these 160 windows would exceed 6 in about a quarter of them).
  for (const std::uint32_t width : {640u, 1278u}) {
    for (const double share : {0.25, 0.5}) {
      const auto r2 = static_cast<float>(share) * z0 * z0;
      for (std::uint32_t y0 = 0; y0 < 60; y0 += 7) {
        for (std::uint32_t x0 = 0; x0 < 600; x0 += 37) {
          int kept = 0;
          for (std::uint32_t y = 0; y < 10; ++y) {
            for (std::uint32_t x = 0; x < 10; ++x) kept += ts::thinning_keeps((y0 + y) * width + x0 + x, r2, z0 * z0) ? 1 : 0;
          }
          ASSERT_NEAR(kept, 100.0 * share, 6.0) << "width " << width << " share " << share << " at " << x0 << ", " << y0;
        }
      }
    }
  }
}

// Brute force over points: the density at a point's cell is the number of points whose cell is within
// k/2 in every axis (O(n^2)); the mask follows the required density at the cell centre's range.
class DensityPoints : public ::testing::TestWithParam<std::tuple<double, double, int>> {};

TEST_P(DensityPoints, MatchesPairwiseCounts) {
  const auto [voxel, min_size, seed] = GetParam();
  std::mt19937 rng(static_cast<unsigned>(seed));
  // A tilted plane frame and points in clumps above it.
  Eigen::Vector3d n(0.05, -1.0, 0.08);
  n.normalize();
  Eigen::Vector4d plane;
  plane << n, 0.7;
  const ts::PlaneFrame frame = ts::make_plane_frame(plane);
  std::vector<tidewatch::Point3f> pts;
  std::uniform_real_distribution<double> lat(-3, 3), fwd(2, 9), up(0.2, 1.5);
  std::normal_distribution<double> g(0, 0.15);
  for (int c = 0; c < 6; ++c) {
    const Eigen::Vector3d centre(lat(rng), fwd(rng), up(rng));
    for (int i = 0; i < 120; ++i) {
      const Eigen::Vector3d q = centre + Eigen::Vector3d(g(rng), g(rng), g(rng));
      pts.push_back(frame.to_camera(q).cast<float>());
    }
  }
  for (int i = 0; i < 200; ++i) pts.push_back(frame.to_camera(Eigen::Vector3d(lat(rng), fwd(rng), up(rng))).cast<float>());
  ts::DensityOptions o;
  o.voxel_size_m = voxel;
  o.min_obstacle_size_m = min_size;
  o.focal_px = 120;
  o.required_fraction = 0.3;
  o.min_required_points = 3;
  o.thin_within_m = seed == 2 ? 6.0 : 0.0;  // the threshold of a thinned cloud (scaled by (Z / Z0)^2)
  ts::VoxelGrid grid;
  ts::voxelise(pts, frame, o, grid);
  ASSERT_EQ(grid.point_cell.size(), pts.size());
  // Reference cell coordinates from the grid's origin and voxel size.
  std::vector<Eigen::Vector3i> cell(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d q = frame.to_plane(pts[i].cast<double>());
    for (int a = 0; a < 3; ++a) {
      int c = static_cast<int>(std::floor((q[a] - grid.origin[a]) / voxel));
      c = std::clamp(c, 0, grid.dims[static_cast<std::size_t>(a)] - 1);
      cell[i][a] = c;
    }
    ASSERT_EQ(grid.point_cell[i], grid.index(cell[i].x(), cell[i].y(), cell[i].z()));
  }
  ts::DensityResult density;
  std::vector<std::uint16_t> tmp;
  ts::threshold_density(grid, frame, o, 1.0, density, tmp);
  const int r = ts::box_size_voxels(o) / 2;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int neighbours = 0;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if ((cell[i] - cell[j]).cwiseAbs().maxCoeff() <= r) ++neighbours;
    }
    const long idx = grid.point_cell[i];
    ASSERT_EQ(density.density[static_cast<std::size_t>(idx)], neighbours) << "point " << i;
    const Eigen::Vector3d centre =
        grid.origin + voxel * Eigen::Vector3d(cell[i].x() + 0.5, cell[i].y() + 0.5, cell[i].z() + 0.5);
    const double range = frame.to_camera(centre).norm();
    // Independent required density: (f s / Z)^2 * min(1, L / (2 Z^2 sigma / (f b))) * fraction, floor 3.
    const double L = ts::box_size_voxels(o) * voxel;
    const double dz = range * range * o.disparity_noise_px / (o.focal_px * o.baseline_m);
    const double thin = o.thin_within_m > 0.0 ? std::min(1.0, range * range / (o.thin_within_m * o.thin_within_m)) : 1.0;
    const double need =
        std::max(3.0, 0.3 * std::pow(o.focal_px * min_size / range, 2) * std::min(1.0, L / (2 * dz)) * thin);
    if (std::abs(neighbours - need) > 1e-6) {
      EXPECT_EQ(density.mask[static_cast<std::size_t>(idx)] != 0, neighbours >= need) << "point " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Grid, DensityPoints,
                         ::testing::Combine(::testing::Values(0.05, 0.1, 0.25), ::testing::Values(0.1, 0.2, 0.5),
                                            ::testing::Values(1, 2)));

// One grid and one result reused over frames of different extents give what fresh ones give (the
// counts and the mask are cleared cell by cell, not as a whole).
TEST(DensityReuse, ReusedGridAndResultEqualFreshOnes) {
  Eigen::Vector4d plane(0.02, -1, 0.03, 0.7);
  plane.head<3>().normalize();
  const ts::PlaneFrame frame = ts::make_plane_frame(plane);
  ts::DensityOptions o;
  o.focal_px = 150;
  o.min_required_points = 3;
  ts::VoxelGrid reused_grid;
  ts::DensityResult reused;
  std::vector<std::uint16_t> tmp;
  std::mt19937 rng(5);
  for (int frame_no = 0; frame_no < 6; ++frame_no) {
    // Clumps in a region whose size and place change from frame to frame.
    const double extent = 2.0 + 3.0 * (frame_no % 3);
    std::uniform_real_distribution<double> lat(-extent, extent), fwd(2, 2 + 2 * extent), up(0.25, 1.2);
    std::normal_distribution<double> g(0, 0.1);
    std::vector<tidewatch::Point3f> pts;
    for (int c = 0; c < 5; ++c) {
      const Eigen::Vector3d centre(lat(rng), fwd(rng), up(rng));
      for (int i = 0; i < 80; ++i) pts.push_back(frame.to_camera(centre + Eigen::Vector3d(g(rng), g(rng), g(rng))).cast<float>());
    }
    ts::voxelise(pts, frame, o, reused_grid);
    ts::threshold_density(reused_grid, frame, o, 1.0, reused, tmp);
    ts::VoxelGrid fresh_grid;
    ts::DensityResult fresh;
    std::vector<std::uint16_t> fresh_tmp;
    ts::voxelise(pts, frame, o, fresh_grid);
    ts::threshold_density(fresh_grid, frame, o, 1.0, fresh, fresh_tmp);
    ASSERT_EQ(reused_grid.dims, fresh_grid.dims);
    EXPECT_EQ(reused_grid.counts, fresh_grid.counts) << "frame " << frame_no;
    EXPECT_EQ(reused.mask, fresh.mask) << "frame " << frame_no;
    EXPECT_EQ(reused.marked, fresh.marked) << "frame " << frame_no;
    EXPECT_GT(fresh.marked_cells, 0);
    long ones = 0;
    for (std::size_t i = 0; i < fresh.mask.size(); ++i) {
      if (!fresh.mask[i]) continue;
      ++ones;
      EXPECT_TRUE(std::binary_search(fresh.marked.begin(), fresh.marked.end(), static_cast<long>(i)));
    }
    EXPECT_EQ(ones, fresh.marked_cells);
  }
}

TEST(Voxelise, HeightAndRangeLimits) {
  Eigen::Vector4d plane(0, -1, 0, 0.7);
  const auto frame = ts::make_plane_frame(plane);
  ts::DensityOptions o;
  o.max_height_m = 2.0;
  o.max_range_m = 10.0;
  std::vector<tidewatch::Point3f> pts = {frame.to_camera({0, 5, 1}).cast<float>(), frame.to_camera({0, 5, 2.5}).cast<float>(),
                                  frame.to_camera({0, 15, 1}).cast<float>(), frame.to_camera({1, 6, 1.2}).cast<float>()};
  ts::VoxelGrid grid;
  ts::voxelise(pts, frame, o, grid);
  EXPECT_GE(grid.point_cell[0], 0);
  EXPECT_EQ(grid.point_cell[1], -1);
  EXPECT_EQ(grid.point_cell[2], -1);
  EXPECT_GE(grid.point_cell[3], 0);
  long total = 0;
  for (auto c : grid.counts) total += c;
  EXPECT_EQ(total, 2);
  // Empty input gives an empty grid, and thresholding it is a no-op.
  ts::voxelise({}, frame, o, grid);
  EXPECT_EQ(grid.cells(), 0);
  ts::DensityResult d;
  std::vector<std::uint16_t> tmp;
  ts::threshold_density(grid, frame, o, 1.0, d, tmp);
  EXPECT_EQ(d.marked_cells, 0);
  // Too many cells is a clear error.
  o.max_grid_cells = 10;
  EXPECT_THROW(ts::voxelise(pts, frame, o, grid), std::invalid_argument);
  // So is a negative or non-finite thinning range, named.
  o.max_grid_cells = ts::DensityOptions{}.max_grid_cells;
  for (const double bad : {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    o.thin_within_m = bad;
    tidewatch::testing::expect_error_naming<std::invalid_argument>([&] { ts::voxelise(pts, frame, o, grid); }, "thin_within_m");
  }
}

// voxelise's counts and row spans against a direct count per point: each point's cell from its own
// plane-frame coordinates, counts saturating at 65535, and per (forward, up) row the range of x cells
// holding a point. Points in cloud order with long runs in one cell (70000 in one, past saturation)
// and in shuffled order (runs of one).
TEST(Voxelise, CountsAndRowSpansMatchADirectCount) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.01, -1.0, 0.02).normalized();
  const auto frame = ts::make_plane_frame(Eigen::Vector4d(up.x(), up.y(), up.z(), 0.7));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> lat(-3, 3), fwd(2, 9), high(0.2, 1.5);
  std::vector<tidewatch::Point3f> pts;
  for (int i = 0; i < 70000; ++i) pts.push_back(frame.to_camera({0.51, 4.03, 0.62}).cast<float>());
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d c(lat(rng), fwd(rng), high(rng));
    for (int j = 0; j < 1 + i % 4; ++j) pts.push_back(frame.to_camera(c).cast<float>());  // short runs
  }
  ts::DensityOptions o;
  for (int order = 0; order < 2; ++order) {
    if (order == 1) std::shuffle(pts.begin(), pts.end(), rng);
    ts::VoxelGrid grid;
    ts::voxelise(pts, frame, o, grid);
    const auto& d = grid.dims;
    std::vector<long> count(static_cast<std::size_t>(d[0]) * d[1] * d[2], 0);
    std::vector<std::pair<int, int>> span(static_cast<std::size_t>(d[1]) * d[2], {1 << 30, -1});
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3f q = grid.plane_points[i];
      const Eigen::Vector3f rel = (q - grid.origin.cast<float>()) * static_cast<float>(1.0 / o.voxel_size_m);
      const int x = std::min(d[0] - 1, static_cast<int>(rel.x()));
      const int y = std::min(d[1] - 1, static_cast<int>(rel.y()));
      const int z = std::min(d[2] - 1, static_cast<int>(rel.z()));
      ASSERT_EQ(grid.point_cell[i], grid.index(x, y, z)) << i;
      ++count[static_cast<std::size_t>(grid.index(x, y, z))];
      auto& sp = span[static_cast<std::size_t>(z) * d[1] + y];
      sp = {std::min(sp.first, x), std::max(sp.second, x)};
    }
    for (std::size_t c = 0; c < count.size(); ++c) {
      ASSERT_EQ(grid.counts[c], std::min(count[c], 65535L)) << order << " cell " << c;
    }
    EXPECT_EQ(*std::max_element(grid.counts.begin(), grid.counts.end()), 65535);
    for (std::size_t r = 0; r < span.size(); ++r) {
      if (span[r].second < 0) {
        EXPECT_TRUE(grid.row_spans[r].empty()) << order << " row " << r;
      } else {
        EXPECT_EQ(grid.row_spans[r].begin, span[r].first) << order << " row " << r;
        EXPECT_EQ(grid.row_spans[r].end, span[r].second + 1) << order << " row " << r;
      }
    }
  }
}

TEST(PlaneFrame, OrthonormalAndHeight) {
  Eigen::Vector3d n(0.1, -0.98, 0.15);
  n.normalize();
  Eigen::Vector4d plane;
  plane << n, 0.8;
  const auto f = ts::make_plane_frame(plane);
  EXPECT_LT((f.rotation * f.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d x(1.5, -0.3, 7.0);
  EXPECT_NEAR(f.to_plane(x).z(), n.dot(x) + 0.8, 1e-12);
  EXPECT_LT((f.to_camera(f.to_plane(x)) - x).norm(), 1e-12);
  EXPECT_NEAR(f.to_plane(Eigen::Vector3d::Zero()).z(), 0.8, 1e-12);  // the camera sits at height d
  EXPECT_GT(f.to_plane(Eigen::Vector3d(0, 0.7, 10)).y(), 9.0);        // forward is along the optical axis
}

// voxelise_above (the level's cut folded into the voxelisation) against the plain way: the points whose
// height, in double, clears epsilon + level_at(forward), kept in order, then voxelise. The same points,
// plane points, cells and counts, and on a grid reused from a larger frame (cells cleared by the
// compacted point_cell). Points within 1e-4 m of the cut are not generated (float against double).
TEST(VoxeliseAbove, EqualsVoxeliseOfWhatAPlainLoopKeeps) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.02, -1.0, 0.01).normalized();
  const auto frame = ts::make_plane_frame(Eigen::Vector4d(up.x(), up.y(), up.z(), 0.7));
  ts::WaterLevelResult level;
  level.applied = true;
  level.c0 = -0.1;  // below 0 near the camera (clamped to 0), past max_level_m far out (clamped)
  level.c1 = 0.004;
  level.c2 = 0.0009;
  level.forward_lo = 2.0;
  level.forward_hi = 18.0;
  level.max_level_m = 0.25;
  const double eps = 0.2;
  const ts::WaterLevelCut cut = ts::WaterLevelCut::of(level, eps);
  ts::DensityOptions o;
  ts::VoxelGrid reused;
  std::mt19937 rng(17);
  for (int frame_no = 0; frame_no < 3; ++frame_no) {
    const double extent = frame_no == 0 ? 8.0 : 3.0;
    std::uniform_real_distribution<double> lat(-extent, extent), fwd(0.5, 24.0), high(0.1, 0.5);
    std::vector<tidewatch::Point3f> pts, plain;
    for (int i = 0; i < 30000; ++i) {
      const Eigen::Vector3d q(lat(rng), fwd(rng), high(rng));
      const double at = eps + level.level_at(q.y());
      if (std::abs(q.z() - at) < 1e-4) continue;
      const tidewatch::Point3f p = frame.to_camera(q).cast<float>();
      for (int run = 0; run < 1 + i % 3; ++run) {
        pts.push_back(p);
        if (q.z() > at) plain.push_back(p);
      }
    }
    ASSERT_GT(plain.size(), pts.size() / 4);
    ASSERT_LT(plain.size(), pts.size() * 9 / 10);
    ts::VoxelGrid ref;
    ts::voxelise(plain, frame, o, ref);
    ts::voxelise_above(pts, cut, frame, o, reused);
    ASSERT_EQ(pts, plain) << "frame " << frame_no;
    ASSERT_EQ(reused.dims, ref.dims);
    EXPECT_EQ(reused.origin, ref.origin);
    EXPECT_EQ(reused.plane_points, ref.plane_points);
    EXPECT_EQ(reused.point_cell, ref.point_cell);
    EXPECT_EQ(reused.counts, ref.counts) << "frame " << frame_no;
  }
  // Points from uncut_from on are kept whatever the cut (upright points added below it): the same as
  // voxelise of what the cut keeps of the first ones followed by all of the rest.
  std::uniform_real_distribution<double> lat(-3.0, 3.0), fwd(0.5, 24.0), high(0.0, 0.5);
  std::vector<tidewatch::Point3f> pts, plain, tail;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d q(lat(rng), fwd(rng), high(rng));
    const double at = eps + level.level_at(q.y());
    if (std::abs(q.z() - at) < 1e-4) continue;
    const tidewatch::Point3f p = frame.to_camera(q).cast<float>();
    pts.push_back(p);
    if (q.z() > at) plain.push_back(p);
  }
  const std::size_t uncut_from = pts.size();
  for (int i = 0; i < 1000; ++i) {
    const tidewatch::Point3f p = frame.to_camera(Eigen::Vector3d(lat(rng), fwd(rng), high(rng))).cast<float>();
    pts.push_back(p);
    tail.push_back(p);
  }
  plain.insert(plain.end(), tail.begin(), tail.end());
  ts::VoxelGrid ref;
  ts::voxelise(plain, frame, o, ref);
  ts::voxelise_above(pts, cut, frame, o, reused, uncut_from);
  ASSERT_EQ(pts, plain);
  EXPECT_EQ(reused.counts, ref.counts);
  EXPECT_EQ(reused.point_cell, ref.point_cell);
}
