// Flood fill and per-object statistics (Algorithm 1 steps 10-11) against brute-force references.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <utility>

#include "tidewatch/surface/obstacles.hpp"

namespace ts = tidewatch::surface;

namespace {

using Cell = std::tuple<int, int, int>;

// BFS over an explicit set of marked cells; components numbered by their smallest cell in memory order
// (z, then y, then x), which is the order the flood fill must use.
std::map<Cell, int> reference_components(const std::set<Cell>& marked, int connectivity) {
  std::map<Cell, int> label;
  // Visit seeds in memory order: sort by (z, y, x).
  std::vector<Cell> order(marked.begin(), marked.end());
  std::sort(order.begin(), order.end(), [](const Cell& a, const Cell& b) {
    return std::make_tuple(std::get<2>(a), std::get<1>(a), std::get<0>(a)) <
           std::make_tuple(std::get<2>(b), std::get<1>(b), std::get<0>(b));
  });
  int next = 0;
  for (const Cell& seed : order) {
    if (label.count(seed)) continue;
    ++next;
    std::deque<Cell> q{seed};
    label[seed] = next;
    while (!q.empty()) {
      const auto [x, y, z] = q.front();
      q.pop_front();
      for (const Cell& other : marked) {
        if (label.count(other)) continue;
        const int dx = std::abs(std::get<0>(other) - x), dy = std::abs(std::get<1>(other) - y),
                  dz = std::abs(std::get<2>(other) - z);
        const bool adjacent = connectivity == 6 ? (dx + dy + dz == 1) : (std::max({dx, dy, dz}) == 1);
        if (adjacent) {
          label[other] = next;
          q.push_back(other);
        }
      }
    }
  }
  return label;
}

}  // namespace

class FloodFillGrid : public ::testing::TestWithParam<std::tuple<int, double, int>> {};

TEST_P(FloodFillGrid, MatchesBfsOverSets) {
  const auto [connectivity, fill, seed] = GetParam();
  std::mt19937 rng(static_cast<unsigned>(seed));
  const std::array<int, 3> dims{9 + seed % 3, 7, 5 + seed % 2};
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  std::set<Cell> marked;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
        if (u(rng) < fill) {
          mask[static_cast<std::size_t>((z * dims[1] + y) * dims[0] + x)] = 1;
          marked.insert({x, y, z});
        }
  const auto ref = reference_components(marked, connectivity);
  int ref_count = 0;
  for (const auto& kv : ref) ref_count = std::max(ref_count, kv.second);
  // Scanning the mask, and from the list of marked cells (as threshold_density gives it).
  std::vector<long> list;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) list.push_back(static_cast<long>(i));
  ts::FloodFillResult from_list;
  ts::flood_fill(mask, dims, connectivity, from_list, &list);
  const ts::FloodFillResult scanned = ts::flood_fill(mask, dims, connectivity);
  for (const ts::FloodFillResult* got : std::vector<const ts::FloodFillResult*>{&scanned, &from_list}) {
    EXPECT_EQ(got->count, ref_count);
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
          const auto l = got->label_of((z * dims[1] + y) * dims[0] + x);
          const auto it = ref.find({x, y, z});
          EXPECT_EQ(static_cast<int>(l), it == ref.end() ? 0 : it->second) << x << "," << y << "," << z;
        }
  }
}

INSTANTIATE_TEST_SUITE_P(Grid, FloodFillGrid,
                         ::testing::Combine(::testing::Values(6, 26), ::testing::Values(0.05, 0.15, 0.3, 0.6),
                                            ::testing::Values(1, 2, 3)));

TEST(FloodFill, RejectsBadConnectivity) {
  EXPECT_THROW(ts::flood_fill(std::vector<std::uint8_t>(8), {2, 2, 2}, 18), std::invalid_argument);
  EXPECT_THROW(ts::flood_fill(std::vector<std::uint8_t>(7), {2, 2, 2}, 6), std::invalid_argument);
}

namespace {
// Voxel grid (0.1 m) and thresholded density of `pts`, with a modest requirement (focal 60 px, at least 5
// points) so that clumps of a few hundred points pass and isolated points do not.
std::pair<ts::VoxelGrid, ts::DensityResult> dense_cells(const std::vector<tidewatch::Point3f>& pts, const ts::PlaneFrame& frame) {
  ts::DensityOptions d;
  d.voxel_size_m = 0.1;
  d.focal_px = 60;
  d.min_required_points = 5;
  std::pair<ts::VoxelGrid, ts::DensityResult> out;
  ts::voxelise(pts, frame, d, out.first);
  std::vector<std::uint16_t> tmp;
  ts::threshold_density(out.first, frame, d, 1.0, out.second, tmp);
  return out;
}
}  // namespace

TEST(ExtractObstacles, StatisticsMatchDirectComputation) {
  std::mt19937 rng(5);
  Eigen::Vector3d n(0.03, -1.0, -0.05);
  n.normalize();
  Eigen::Vector4d plane;
  plane << n, 0.7;
  const ts::PlaneFrame frame = ts::make_plane_frame(plane);
  // Three separated clumps (plane frame) plus isolated points.
  const std::vector<Eigen::Vector3d> centres = {{-2, 5, 0.6}, {1.5, 8, 0.5}, {0, 12, 1.0}};
  std::vector<tidewatch::Point3f> pts;
  std::vector<int> truth;
  std::uniform_real_distribution<double> box(-0.25, 0.25);
  for (std::size_t c = 0; c < centres.size(); ++c) {
    for (int i = 0; i < 400; ++i) {
      pts.push_back(frame.to_camera(centres[c] + Eigen::Vector3d(box(rng), box(rng), box(rng))).cast<float>());
      truth.push_back(static_cast<int>(c));
    }
  }
  std::uniform_real_distribution<double> lat(-6, 6), fwd(3, 15), up(0.3, 2);
  for (int i = 0; i < 30; ++i) {
    pts.push_back(frame.to_camera({lat(rng), fwd(rng), up(rng)}).cast<float>());
    truth.push_back(-1);
  }
  const auto cells = dense_cells(pts, frame);
  const ts::VoxelGrid& grid = cells.first;
  const ts::DensityResult& density = cells.second;
  ts::ObstacleOptions o;
  o.min_points = 50;
  o.max_base_height_m = 0.0;  // off: the third clump floats (base ~0.75 m)
  const auto result = ts::extract_obstacles(pts, grid, density, frame, o);
  ASSERT_EQ(result.obstacles.size(), 3u);
  // With the floating-object rule only the clumps whose lowest point is below 0.6 m remain.
  o.max_base_height_m = 0.6;
  const auto grounded = ts::extract_obstacles(pts, grid, density, frame, o);
  ASSERT_EQ(grounded.obstacles.size(), 2u);
  EXPECT_EQ(grounded.rejected_floating, 1);
  for (const auto& ob : grounded.obstacles) EXPECT_LE(ob.min_plane.z(), 0.6);
  for (const auto& ob : result.obstacles) {
    // Members: the clump's points (possibly a few isolated ones falling into its cells).
    std::map<int, int> votes;
    for (int m : ob.members) votes[truth[static_cast<std::size_t>(m)]]++;
    int best = -1, best_votes = 0;
    for (auto [k, v] : votes)
      if (v > best_votes) best = k, best_votes = v;
    ASSERT_GE(best, 0);
    EXPECT_GE(best_votes, 380);
    // Direct statistics over the member list.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    Eigen::Vector3d plo = lo, phi = hi;
    double nearest = 1e9;
    for (int m : ob.members) {
      const Eigen::Vector3d p = pts[static_cast<std::size_t>(m)].cast<double>();
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      const Eigen::Vector3d q = frame.to_plane(p);
      plo = plo.cwiseMin(q);
      phi = phi.cwiseMax(q);
      nearest = std::min(nearest, p.norm());
    }
    EXPECT_EQ(ob.point_count, static_cast<int>(ob.members.size()));
    EXPECT_EQ(ob.member_points.size(), ob.members.size());
    EXPECT_LT((ob.centre - sum / ob.point_count).norm(), 1e-9);
    EXPECT_LT((ob.min_camera - lo).norm(), 1e-9);
    EXPECT_LT((ob.max_camera - hi).norm(), 1e-9);
    EXPECT_LT((ob.min_plane - plo).norm(), 1e-6);
    EXPECT_LT((ob.max_plane - phi).norm(), 1e-6);
    EXPECT_NEAR(ob.range_m, nearest, 1e-6);
    // View frame: plane frame turned so that forward points at the centre.
    const Eigen::Vector3d cq = frame.to_plane(ob.centre);
    const double b = std::atan2(cq.x(), cq.y());
    Eigen::Vector3d vlo = Eigen::Vector3d::Constant(1e9), vhi = -vlo;
    for (int m : ob.members) {
      const Eigen::Vector3d q = frame.to_plane(pts[static_cast<std::size_t>(m)].cast<double>());
      const Eigen::Vector3d v(q.x() * std::cos(b) - q.y() * std::sin(b), q.x() * std::sin(b) + q.y() * std::cos(b), q.z());
      vlo = vlo.cwiseMin(v);
      vhi = vhi.cwiseMax(v);
    }
    EXPECT_NEAR(ob.view_bearing_rad, b, 1e-9);
    EXPECT_LT((ob.min_view - vlo).norm(), 1e-6);
    EXPECT_LT((ob.max_view - vhi).norm(), 1e-6);
    // The view cuboid's corners are the plane-frame corners of that box turned back.
    const auto corners = ob.view_cuboid_corners(frame);
    const Eigen::Vector3d c7 = frame.to_plane(corners[7]);
    EXPECT_NEAR(c7.x() * std::cos(b) - c7.y() * std::sin(b), vhi.x(), 1e-6);
    EXPECT_NEAR(c7.x() * std::sin(b) + c7.y() * std::cos(b), vhi.y(), 1e-6);
    EXPECT_NEAR(c7.z(), vhi.z(), 1e-6);
    EXPECT_NEAR(ob.centre_range_m, ob.centre.norm(), 1e-12);
    // The clump centre in the plane frame is recovered.
    EXPECT_LT((frame.to_plane(ob.centre) - centres[static_cast<std::size_t>(best)]).norm(), 0.05);
  }
  // Sorted by range.
  for (std::size_t i = 1; i < result.obstacles.size(); ++i) {
    EXPECT_LE(result.obstacles[i - 1].range_m, result.obstacles[i].range_m);
  }
}

// The member lists against the flood fill's labels: every point whose cell carries an obstacle's label, in
// point order. extract_obstacles sizes the lists from the grid's cell counts; with counts that do not add
// up (here: all zero, or one cell short) it must rebuild them and give the same lists.
TEST(ExtractObstacles, MembersAreThePointsOfTheLabelledCellsWhateverTheCounts) {
  std::mt19937 rng(8);
  const ts::PlaneFrame frame = ts::make_plane_frame(Eigen::Vector4d(0, -1, 0, 0.7));
  std::vector<tidewatch::Point3f> pts;
  std::uniform_real_distribution<double> box(-0.3, 0.3);
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(-2, 6, 0.6), Eigen::Vector3d(2, 9, 0.8)}) {
    for (int i = 0; i < 600; ++i) {
      pts.push_back(frame.to_camera(centre + Eigen::Vector3d(box(rng), box(rng), box(rng))).cast<float>());
    }
  }
  std::shuffle(pts.begin(), pts.end(), rng);  // the clumps' points interleaved in the cloud
  const auto cells = dense_cells(pts, frame);
  const ts::VoxelGrid& grid = cells.first;
  const ts::DensityResult& density = cells.second;
  ts::ObstacleOptions o;
  o.min_points = 50;
  o.max_base_height_m = 0.0;
  o.merge_gap_m = 0.0;
  ts::FloodFillResult ff;
  const auto result = ts::extract_obstacles(pts, grid, density, frame, o, &ff);
  ASSERT_EQ(result.obstacles.size(), 2u);
  for (const auto& ob : result.obstacles) {
    ASSERT_FALSE(ob.members.empty());
    const auto label_of = [&](std::size_t i) { return ff.label_of(grid.point_cell[i]); };
    const std::uint32_t label = label_of(static_cast<std::size_t>(ob.members.front()));
    std::vector<int> expected;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (grid.point_cell[i] >= 0 && label_of(i) == label) expected.push_back(static_cast<int>(i));
    }
    EXPECT_EQ(ob.members, expected);
  }
  for (int variant = 0; variant < 2; ++variant) {
    ts::VoxelGrid wrong = grid;
    if (variant == 0) {
      std::fill(wrong.counts.begin(), wrong.counts.end(), std::uint16_t{0});
    } else {
      --wrong.counts[static_cast<std::size_t>(wrong.point_cell[static_cast<std::size_t>(result.obstacles[0].members[0])])];
    }
    const auto again = ts::extract_obstacles(pts, wrong, density, frame, o);
    ASSERT_EQ(again.obstacles.size(), result.obstacles.size()) << variant;
    for (std::size_t k = 0; k < again.obstacles.size(); ++k) {
      EXPECT_EQ(again.obstacles[k].members, result.obstacles[k].members) << variant;
    }
  }
}

// RiseMoments::fit against a least-squares fit written out here: the points turned into the view frame
// of their mean's bearing, forward regressed on height over centred coordinates, Pearson's correlation.
// Sums of two halves give the fit of the whole.
TEST(RiseFit, MatchesDirectRegressionInTheViewFrame) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_real_distribution<double> ux(-8, 8), uy(2, 20), us(-6, 6);
    const double cx = ux(rng), cy = uy(rng), slope = us(rng), noise = 0.02 + 0.3 * (trial % 4);
    std::vector<Eigen::Vector3f> pts(200 + 50 * trial);
    for (auto& p : pts) {
      const double h = 0.2 + 0.3 * std::abs(g(rng));
      const double bearing = std::atan2(cx, cy);
      const double along = slope * h + noise * g(rng), across = 0.3 * g(rng);
      p = Eigen::Vector3f(static_cast<float>(cx + along * std::sin(bearing) + across * std::cos(bearing)),
                          static_cast<float>(cy + along * std::cos(bearing) - across * std::sin(bearing)),
                          static_cast<float>(h));
    }
    ts::RiseMoments all, first, second;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      all.add(pts[i]);
      (i < pts.size() / 3 ? first : second).add(pts[i]);
      mean += pts[i].cast<double>();
    }
    mean /= static_cast<double>(pts.size());
    const double b = std::atan2(mean.x(), mean.y());
    double mf = 0, mz = 0;
    std::vector<double> f(pts.size()), z(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      f[i] = std::sin(b) * pts[i].x() + std::cos(b) * pts[i].y();
      z[i] = pts[i].z();
      mf += f[i] / static_cast<double>(pts.size());
      mz += z[i] / static_cast<double>(pts.size());
    }
    double sfz = 0, szz = 0, sff = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      sfz += (f[i] - mf) * (z[i] - mz);
      szz += (z[i] - mz) * (z[i] - mz);
      sff += (f[i] - mf) * (f[i] - mf);
    }
    const double run = sfz / szz, corr = sfz / std::sqrt(szz * sff);
    const ts::RiseFit fit = all.fit();
    EXPECT_TRUE(fit.fitted);
    EXPECT_NEAR(fit.run_per_rise, run, 1e-4 * (1 + std::abs(run))) << trial;
    EXPECT_NEAR(fit.correlation, corr, 1e-5) << trial;
    EXPECT_NEAR(fit.angle_deg, std::atan2(1.0, run) * 180 / 3.14159265358979323846, 1e-3) << trial;
    EXPECT_NEAR(fit.run_per_rise, slope, 0.25 + 2 * noise) << trial;  // recovers the generating slope
    first += second;
    EXPECT_NEAR(first.fit().run_per_rise, fit.run_per_rise, 1e-9 * (1 + std::abs(run))) << trial;
  }
  // Degenerate: a single point, and points at one height.
  ts::RiseMoments one;
  one.add(Eigen::Vector3f(1, 5, 0.3f));
  EXPECT_EQ(one.fit().angle_deg, 90.0);
  EXPECT_FALSE(one.fit().fitted);
  ts::RiseMoments flat;
  for (int i = 0; i < 10; ++i) flat.add(Eigen::Vector3f(0, 5.0f + 0.1f * static_cast<float>(i), 0.3f));
  EXPECT_EQ(flat.fit().run_per_rise, 0.0);
  EXPECT_EQ(flat.fit().correlation, 0.0);
}
