#include "tidewatch/surface/obstacles.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

FloodFillResult flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity) {
  FloodFillResult out;
  flood_fill(mask, dims, connectivity, out);
  return out;
}

void flood_fill(const std::vector<std::uint8_t>& mask, const std::array<int, 3>& dims, int connectivity,
                FloodFillResult& result, const std::vector<long>* marked) {
  if (connectivity != 6 && connectivity != 26) {
    throw std::invalid_argument("flood_fill: connectivity must be 6 or 26, got " + std::to_string(connectivity));
  }
  const long nx = dims[0], ny = dims[1], nz = dims[2];
  const long cells = nx * ny * nz;
  if (static_cast<long>(mask.size()) != cells) throw std::invalid_argument("flood_fill: mask size != dims");
  // Clear what the previous fill wrote, then grow the dense array if this grid is larger.
  for (long c : result.cells) {
    if (static_cast<std::size_t>(c) < result.dense.size()) result.dense[static_cast<std::size_t>(c)] = 0;
  }
  if (result.dense.size() < static_cast<std::size_t>(cells)) result.dense.resize(static_cast<std::size_t>(cells), 0);
  result.cells.clear();
  const std::uint8_t* m = mask.data();
  if (marked != nullptr) {
    result.cells = *marked;
    for (long c : result.cells) {
      if (c < 0 || c >= cells) throw std::invalid_argument("flood_fill: a marked cell lies outside the grid");
    }
  } else {
    for (long c = 0; c < cells; ++c)
      if (m[c]) result.cells.push_back(c);
  }
  result.cell_labels.assign(result.cells.size(), 0);
  result.count = 0;
  // Neighbour offsets (dx, dy, dz) and their linear form.
  struct Offset {
    int dx, dy, dz;
    long linear;
  };
  std::vector<Offset> offsets;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (manhattan == 0 || (connectivity == 6 && manhattan != 1)) continue;
        offsets.push_back({dx, dy, dz, (dz * ny + dy) * nx + dx});
      }
  std::uint32_t* labels = result.dense.data();
  // Marked cells not yet labelled hold kUnlabelled, so one load per neighbour tells whether to take it.
  constexpr std::uint32_t kUnlabelled = 0xffffffffu;
  for (long c : result.cells) labels[c] = kUnlabelled;
  // The stack carries each cell's coordinates with its index, so no cell is divided back into them.
  struct Cell {
    long index;
    int x, y, z;
  };
  std::vector<Cell> stack;
  for (long seed : result.cells) {
    if (labels[seed] != kUnlabelled) continue;
    const auto label = static_cast<std::uint32_t>(++result.count);
    labels[seed] = label;
    stack.clear();
    stack.push_back({seed, static_cast<int>(seed % nx), static_cast<int>((seed / nx) % ny), static_cast<int>(seed / (nx * ny))});
    while (!stack.empty()) {
      const Cell c = stack.back();
      stack.pop_back();
      const bool interior = c.x > 0 && c.x < nx - 1 && c.y > 0 && c.y < ny - 1 && c.z > 0 && c.z < nz - 1;
      if (interior) {  // every neighbour exists: one load and compare each
        for (const Offset& o : offsets) {
          const long n = c.index + o.linear;
          if (labels[n] == kUnlabelled) {
            labels[n] = label;
            stack.push_back({n, c.x + o.dx, c.y + o.dy, c.z + o.dz});
          }
        }
        continue;
      }
      for (const Offset& o : offsets) {
        const int xx = c.x + o.dx, yy = c.y + o.dy, zz = c.z + o.dz;
        if (xx < 0 || xx >= nx || yy < 0 || yy >= ny || zz < 0 || zz >= nz) continue;
        const long n = c.index + o.linear;
        if (labels[n] == kUnlabelled) {
          labels[n] = label;
          stack.push_back({n, xx, yy, zz});
        }
      }
    }
  }
  result.cell_labels.resize(result.cells.size());
  for (std::size_t i = 0; i < result.cells.size(); ++i) result.cell_labels[i] = labels[result.cells[i]];
}

// Plane frame -> view frame of bearing b (forward axis along the bearing).
Eigen::Matrix3d view_from_plane(double b) {
  Eigen::Matrix3d r;
  r << std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b), 0, 0, 0, 1;
  return r;
}

std::array<Eigen::Vector3d, 8> Obstacle::view_cuboid_corners(const PlaneFrame& frame, const Eigen::Vector3d& lo,
                                                             const Eigen::Vector3d& hi) const {
  const Eigen::Matrix3d plane_from_view = view_from_plane(view_bearing_rad).transpose();
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d v((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    corners[static_cast<std::size_t>(i)] = frame.to_camera(plane_from_view * v);
  }
  return corners;
}

RiseMoments& RiseMoments::operator+=(const RiseMoments& o) {
  n += o.n;
  sum += o.sum;
  xx += o.xx;
  xy += o.xy;
  yy += o.yy;
  xz += o.xz;
  yz += o.yz;
  zz += o.zz;
  return *this;
}

RiseFit RiseMoments::fit() const {
  RiseFit f;
  if (n < 2.0) return f;
  f.fitted = true;
  const Eigen::Vector3d m = sum / n;
  const double b = std::atan2(m.x(), m.y());
  const double s = std::sin(b), c = std::cos(b);
  // Forward along the bearing is s x + c y (view_from_plane), so its (co)variances follow from those of x, y.
  const double var_z = std::max(0.0, zz / n - m.z() * m.z());
  const double cov_fz = s * (xz / n - m.x() * m.z()) + c * (yz / n - m.y() * m.z());
  const double var_f = std::max(0.0, s * s * (xx / n - m.x() * m.x()) + c * c * (yy / n - m.y() * m.y()) +
                                         2.0 * s * c * (xy / n - m.x() * m.y()));
  constexpr double kTiny = 1e-12;  // m^2: a spread of a micrometre
  if (var_z > kTiny) f.run_per_rise = cov_fz / var_z;
  if (var_z > kTiny && var_f > kTiny) f.correlation = std::clamp(cov_fz / std::sqrt(var_z * var_f), -1.0, 1.0);
  f.angle_deg = std::atan2(1.0, f.run_per_rise) * 180.0 / 3.14159265358979323846;
  return f;
}

namespace {

/// Whether the slope test judges n points with heights [lo_z, hi_z] at all (see ObstacleOptions): at
/// least min_points of them, min_rise_height_m of height, wholly below the camera.
bool slope_testable(double n, float lo_z, float hi_z, double camera_height_m, const ObstacleOptions& o) {
  return n >= o.min_points && hi_z - lo_z >= o.min_rise_height_m && hi_z < camera_height_m;
}

/// The slope test's verdict on points with sums `m` and heights [lo_z, hi_z] (see ObstacleOptions): a
/// steady gentle ramp or a steady overhang, wholly below the camera.
bool fails_slope_test(const RiseMoments& m, float lo_z, float hi_z, double camera_height_m, const ObstacleOptions& o) {
  if (!slope_testable(m.n, lo_z, hi_z, camera_height_m, o)) return false;
  const RiseFit f = m.fit();
  const bool gentle = f.angle_deg < o.min_rise_angle_deg && f.correlation >= o.min_rise_correlation;
  const bool overhang = f.angle_deg > o.max_rise_angle_deg && f.correlation <= -o.min_rise_correlation;
  return gentle || overhang;
}

/// A plane-frame point widens a box and a bearing interval (as lateral / forward; points with forward
/// <= 0.05 m have no bearing). Called once per member in the grouping pass: kept inline (as a separate
/// function the compiler did not inline it, which cost the pass about a fifth on a cloud with a boat
/// filling the view).
#if defined(__GNUC__)
[[gnu::always_inline]]
#endif
inline void grow_box(Eigen::Vector3f& box_lo, Eigen::Vector3f& box_hi, float& t_lo, float& t_hi, const Eigen::Vector3f& q) {
  box_lo = box_lo.cwiseMin(q);
  box_hi = box_hi.cwiseMax(q);
  if (q.y() > 0.05f) {
    const float t = q.x() / q.y();
    t_lo = std::min(t_lo, t);
    t_hi = std::max(t_hi, t);
  }
}

/// What extract_obstacles keeps per flood-fill component besides its members: the plane-frame box, the
/// bearing interval (tangents) and the slope test's sums (n > 0 only for components tested whole).
struct ComponentGeometry {
  std::vector<Eigen::Vector3f> lo, hi;
  std::vector<float> tan_lo, tan_hi;
  std::vector<RiseMoments> moments;
};

/// Keeps the members m of component k whose slice (slice_index[m]) slice_fails does not mark, and
/// recomputes the component's box and bearing interval from them; `point_of(m)` is member m in the
/// plane frame (read before its slot is overwritten). The slope test's sums are cleared, or gathered
/// again over the kept members when `refit_moments` and they had been gathered. Returns how many are kept.
template <class PointOf>
std::size_t keep_unmarked_slices(std::vector<int>& members, ComponentGeometry& g, std::size_t k,
                                 const std::vector<std::uint32_t>& slice_index,
                                 const std::vector<std::uint8_t>& slice_fails, const PointOf& point_of,
                                 bool refit_moments) {
  const float finf = std::numeric_limits<float>::infinity();
  g.lo[k] = Eigen::Vector3f::Constant(finf);
  g.hi[k] = Eigen::Vector3f::Constant(-finf);
  g.tan_lo[k] = finf;
  g.tan_hi[k] = -finf;
  const bool refit = refit_moments && g.moments[k].n > 0;
  g.moments[k] = RiseMoments{};
  std::size_t kept = 0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    if (slice_fails[slice_index[m]]) continue;
    const Eigen::Vector3f q = point_of(m);
    grow_box(g.lo[k], g.hi[k], g.tan_lo[k], g.tan_hi[k], q);
    if (refit) g.moments[k].add(q);
    members[kept++] = members[m];
  }
  members.resize(kept);
  return kept;
}

/// The slope test (see ObstacleOptions): drops components that are a steady gentle ramp or overhang
/// wholly below the camera, then removes such vertical slices (rise_slice_m across the bearing) from
/// the others, updating their box and bearing interval. `plane_point(i)` is member i in the plane frame.
template <class PlanePoint>
void apply_slope_test(std::vector<Obstacle>& objects, ComponentGeometry& g, const PlanePoint& plane_point,
                      double camera_height_m, const ObstacleOptions& options, ObstacleResult& result) {
  const float finf = std::numeric_limits<float>::infinity();
  std::vector<RiseMoments> slice_moments;
  std::vector<float> slice_lo, slice_hi, lateral;
  std::vector<Eigen::Vector3f> member_q;
  std::vector<std::uint32_t> slice_index;
  std::vector<int> slice_count;
  std::vector<std::uint8_t> slice_fails;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    auto& members = objects[k].members;
    if (static_cast<int>(members.size()) < options.min_points) continue;
    if (slope_testable(static_cast<double>(members.size()), g.lo[k].z(), g.hi[k].z(), camera_height_m, options)) {
      // The whole component. Only components below the camera are tested whole, and they are few and
      // small: their sums are gathered here rather than for every point in the grouping pass.
      for (int i : members) g.moments[k].add(plane_point(static_cast<std::size_t>(i)));
      if (fails_slope_test(g.moments[k], g.lo[k].z(), g.hi[k].z(), camera_height_m, options)) {
        members.clear();
        ++result.rejected_slope;
        continue;
      }
    }
    // Then its vertical slices across the bearing: a false patch that touches a real obstacle in 3D
    // is one component with it, and only its own slices are a ramp.
    if (options.rise_slice_m <= 0.0 || !(g.tan_lo[k] <= g.tan_hi[k])) continue;
    const double b = std::atan(0.5 * (static_cast<double>(g.tan_lo[k]) + g.tan_hi[k]));
    const float sb = static_cast<float>(std::sin(b)), cb = static_cast<float>(std::cos(b));
    // The members' points are copied once, so that the passes below read them in sequence.
    member_q.resize(members.size());
    lateral.resize(members.size());
    float lat_min = finf, lat_max = -finf;
    for (std::size_t m = 0; m < members.size(); ++m) {
      const Eigen::Vector3f q = member_q[m] = plane_point(static_cast<std::size_t>(members[m]));
      lateral[m] = view_lateral(q.x(), q.y(), cb, sb);
      lat_min = std::min(lat_min, lateral[m]);
      lat_max = std::max(lat_max, lateral[m]);
    }
    const auto width = static_cast<float>(options.rise_slice_m);
    const std::size_t slices = static_cast<std::size_t>((lat_max - lat_min) / width) + 1;
    if (slices < 2 || slices > 100000) continue;
    slice_lo.assign(slices, finf);
    slice_hi.assign(slices, -finf);
    slice_count.assign(slices, 0);
    slice_index.resize(members.size());
    // Each member's slice, in a loop of its own that the compiler vectorises (slices <= 100000, so
    // the quotient fits an int; the same truncation as the size_t conversion).
    const int last_slice = static_cast<int>(slices) - 1;
    for (std::size_t m = 0; m < members.size(); ++m) {
      slice_index[m] = static_cast<std::uint32_t>(std::min(last_slice, static_cast<int>((lateral[m] - lat_min) / width)));
    }
    {
      // Neighbouring members mostly share a slice: as in the grouping pass, a run of one slice is
      // accumulated in locals and folded into the arrays when the slice changes.
      std::uint32_t run = 0;
      float run_lo = finf, run_hi = -finf;
      int run_count = 0;
      const auto fold = [&] {
        slice_lo[run] = std::min(slice_lo[run], run_lo);
        slice_hi[run] = std::max(slice_hi[run], run_hi);
        slice_count[run] += run_count;
      };
      for (std::size_t m = 0; m < members.size(); ++m) {
        const std::uint32_t sl = slice_index[m];
        if (sl != run) {
          fold();
          run = sl;
          run_lo = finf;
          run_hi = -finf;
          run_count = 0;
        }
        run_lo = std::min(run_lo, member_q[m].z());
        run_hi = std::max(run_hi, member_q[m].z());
        ++run_count;
      }
      fold();
    }
    // Only slices that can fail (enough points and height, below the camera) need their sums: the
    // slices of a boat or a pier mostly reach above the camera.
    slice_fails.assign(slices, 0);
    bool any_candidate = false;
    for (std::size_t sl = 0; sl < slices; ++sl) {
      slice_fails[sl] = slope_testable(slice_count[sl], slice_lo[sl], slice_hi[sl], camera_height_m, options);
      any_candidate |= slice_fails[sl] != 0;
    }
    if (!any_candidate) continue;
    slice_moments.assign(slices, RiseMoments{});
    for (std::size_t m = 0; m < members.size(); ++m) {
      if (slice_fails[slice_index[m]]) slice_moments[slice_index[m]].add(member_q[m]);
    }
    int failing = 0;
    for (std::size_t sl = 0; sl < slices; ++sl) {
      slice_fails[sl] = slice_fails[sl] &&
                        fails_slope_test(slice_moments[sl], slice_lo[sl], slice_hi[sl], camera_height_m, options);
      failing += slice_fails[sl];
    }
    if (failing == 0) continue;
    result.slope_slices += failing;
    // Keep the members of the other slices, and their box and bearing interval.
    const std::size_t kept = keep_unmarked_slices(members, g, k, slice_index, slice_fails,
                                                  [&](std::size_t m) { return member_q[m]; }, false);
    if (static_cast<int>(kept) < options.min_points) {
      members.clear();
      ++result.rejected_slope;
    }
  }
}

/// The support test (see ObstacleOptions::max_see_through): per component, the support sample's points on
/// the window rays under it, from its bearing wedge's bins; components seen through are dropped.
std::vector<SeeThrough> apply_support_test(std::vector<Obstacle>& objects, ComponentGeometry& g,
                                           const SupportInput& support,
                                           const ObstacleOptions& options, ObstacleResult& result) {
  std::vector<SeeThrough> support_of(objects.size());
  const std::vector<Eigen::Vector3f>& pts = *support.plane_points;
  const std::size_t bins = support.bin_start.size() > 1 ? support.bin_start.size() - 1 : 0;
  // The support sample's points on the window rays of a wedge [tan_lo, tan_hi] under a far side at
  // far_m and a lowest point low_m, read from the wedge's bins.
  const auto test = [&](float tan_lo, float tan_hi, float far_m, float low_m) {
    const double beyond = options.see_through_tolerance_m + 3.0 * support.depth_spread_per_m2 * far_m * far_m;
    const Eigen::Vector3f* first = pts.data();
    const Eigen::Vector3f* last = pts.data() + pts.size();
    if (bins > 0 && support.bin_start.back() == pts.size() && tan_lo <= tan_hi) {
      first = pts.data() + support.bin_start[support.bin_of(tan_lo)];
      last = pts.data() + support.bin_start[support.bin_of(tan_hi) + 1];
    }
    return see_through(tan_lo, tan_hi, far_m, low_m, first, last, support.camera_height_m, beyond);
  };
  const auto seen_through = [&](const SeeThrough& st) {
    return st.rays >= options.min_see_through_rays && st.fraction() > options.max_see_through;
  };
  for (std::size_t k = 0; k < objects.size(); ++k) {
    auto& members = objects[k].members;
    // Components below min_points are dropped anyway.
    if (static_cast<int>(members.size()) < options.min_points) continue;
    support_of[k] = test(g.tan_lo[k], g.tan_hi[k], g.hi[k].y(), g.lo[k].z());
    if (!seen_through(support_of[k])) continue;
    members.clear();
    ++result.rejected_see_through;
  }
  return support_of;
}

/// Fragments of one object (see ObstacleOptions::merge_gap_m): union-find over components whose boxes
/// are closer than merge_gap_m on every axis, repeated until no merge happens (a merged box can reach a
/// third component). The merged component takes the members (in point order), voxels, support counts,
/// slope sums and box of both; the other is left empty.
void merge_components(std::vector<Obstacle>& objects, ComponentGeometry& g, std::vector<int>& cells_per,
                      std::vector<SeeThrough>& support_of, const ObstacleOptions& options, ObstacleResult& result) {
  std::vector<std::size_t> parent(objects.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
  auto find = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  const float gap = static_cast<float>(options.merge_gap_m);
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < objects.size(); ++a) {
      if (find(a) != a || objects[a].members.empty()) continue;
      for (std::size_t b = a + 1; b < objects.size(); ++b) {
        if (find(b) != b || objects[b].members.empty()) continue;
        const bool near = ((g.lo[b] - g.hi[a]).array() <= gap).all() && ((g.lo[a] - g.hi[b]).array() <= gap).all();
        if (!near) continue;
        parent[b] = a;
        // Both member lists are in point order; merging keeps the union in point order.
        auto& into = objects[a].members;
        const auto old_size = static_cast<std::ptrdiff_t>(into.size());
        into.insert(into.end(), objects[b].members.begin(), objects[b].members.end());
        std::inplace_merge(into.begin(), into.begin() + old_size, into.end());
        objects[b].members.clear();
        cells_per[a] += cells_per[b];
        support_of[a].rays += support_of[b].rays;
        support_of[a].beyond += support_of[b].beyond;
        if (g.moments[a].n > 0 && g.moments[b].n > 0) {
          g.moments[a] += g.moments[b];
        } else {
          g.moments[a] = RiseMoments{};  // one part was not tested: no fit for the whole
        }
        g.lo[a] = g.lo[a].cwiseMin(g.lo[b]);
        g.hi[a] = g.hi[a].cwiseMax(g.hi[b]);
        ++result.merged;
        merged = true;
      }
    }
  }
}

}  // namespace

ObstacleResult extract_obstacles(const std::vector<Point3f>& points, const VoxelGrid& grid,
                                 const DensityResult& density, const PlaneFrame& frame,
                                 const ObstacleOptions& options, FloodFillResult* workspace,
                                 const SupportInput* support) {
  if (options.min_points < 1) throw std::invalid_argument("obstacle options: min_points must be >= 1");
  if (!(options.max_base_height_m >= 0.0)) throw std::invalid_argument("obstacle options: max_base_height_m must be >= 0");
  if (!(options.min_hidden_below >= 0.0 && options.min_hidden_below <= 1.0))
    throw std::invalid_argument("obstacle options: min_hidden_below must be in [0, 1]");
  if (!(options.min_rise_angle_deg >= 0.0 && options.min_rise_angle_deg < 90.0))
    throw std::invalid_argument("obstacle options: min_rise_angle_deg must be in [0, 90)");
  if (!(options.max_rise_angle_deg > 90.0 && options.max_rise_angle_deg <= 180.0))
    throw std::invalid_argument("obstacle options: max_rise_angle_deg must be in (90, 180]");
  if (!(options.min_rise_correlation >= 0.0 && options.min_rise_correlation <= 1.0))
    throw std::invalid_argument("obstacle options: min_rise_correlation must be in [0, 1]");
  if (!(options.min_rise_height_m >= 0.0)) throw std::invalid_argument("obstacle options: min_rise_height_m must be >= 0");
  if (!(options.rise_slice_m >= 0.0)) throw std::invalid_argument("obstacle options: rise_slice_m must be >= 0");
  if (grid.point_cell.size() != points.size()) {
    throw std::invalid_argument("extract_obstacles: the grid was not built from these points");
  }
  ObstacleResult result;
  FloodFillResult local;
  FloodFillResult& ff = workspace ? *workspace : local;
  // The marked-cell list of threshold_density when it describes this mask (a hand-made DensityResult
  // may carry only the mask).
  const bool have_list = density.marked_cells > 0 && static_cast<long>(density.marked.size()) == density.marked_cells;
  flood_fill(density.mask, grid.dims, options.connectivity, ff, have_list ? &density.marked : nullptr);
  const bool have_plane_points = grid.plane_points.size() == points.size();
  const auto plane_point = [&](std::size_t i) -> Eigen::Vector3f {
    return have_plane_points ? grid.plane_points[i] : frame.to_plane(points[i].cast<double>()).cast<float>();
  };
  result.components = ff.count;
  if (ff.count == 0) return result;
  std::vector<Obstacle> objects(static_cast<std::size_t>(ff.count));
  std::vector<int> cells_per(static_cast<std::size_t>(ff.count), 0);
  for (std::uint32_t l : ff.cell_labels) ++cells_per[l - 1];
  // Plane-frame boxes of the components (to merge fragments of one object, see ObstacleOptions), their
  // bearing intervals as lateral / forward, and the slope test's sums (only for the components it tests).
  const float finf = std::numeric_limits<float>::infinity();
  ComponentGeometry g;
  g.lo.assign(objects.size(), Eigen::Vector3f::Constant(finf));
  g.hi.assign(objects.size(), Eigen::Vector3f::Constant(-finf));
  g.tan_lo.assign(objects.size(), finf);
  g.tan_hi.assign(objects.size(), -finf);
  g.moments.resize(objects.size());
  {
    // Each component's member count is the sum of its cells' point counts: the member lists are sized
    // once and written through a local index (a push_back per point chains every point through the
    // vector's end in memory). Should the counts not add up (a cell saturated at 65535 points, or a
    // grid whose counts do not describe these points), the lists are rebuilt with push_back below.
    std::vector<std::size_t> expected(objects.size(), 0), written(objects.size(), 0);
    if (grid.counts.size() == static_cast<std::size_t>(grid.cells())) {
      for (std::size_t j = 0; j < ff.cells.size(); ++j) {
        expected[ff.cell_labels[j] - 1] += grid.counts[static_cast<std::size_t>(ff.cells[j])];
      }
    }
    for (std::size_t k = 0; k < objects.size(); ++k) objects[k].members.resize(expected[k]);
    // Neighbouring points mostly share a component: its box, bearing interval and write position are
    // kept in locals while the label stays the same and folded into the arrays when it changes (min and
    // max are exact, so the order does not matter), instead of every point updating them through memory.
    std::uint32_t current = 0;
    Eigen::Vector3f run_lo, run_hi;
    float run_tan_lo = finf, run_tan_hi = -finf;
    int* run_out = nullptr;
    std::size_t run_written = 0, run_capacity = 0;
    const auto fold = [&] {
      if (current == 0) return;
      const std::size_t k = current - 1;
      g.lo[k] = g.lo[k].cwiseMin(run_lo);
      g.hi[k] = g.hi[k].cwiseMax(run_hi);
      g.tan_lo[k] = std::min(g.tan_lo[k], run_tan_lo);
      g.tan_hi[k] = std::max(g.tan_hi[k], run_tan_hi);
      written[k] = run_written;
    };
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::int32_t c = grid.point_cell[i];
      if (c < 0) continue;
      const std::uint32_t l = ff.dense[static_cast<std::size_t>(c)];
      if (!l) continue;
      if (l != current) {
        fold();
        current = l;
        run_lo = Eigen::Vector3f::Constant(finf);
        run_hi = Eigen::Vector3f::Constant(-finf);
        run_tan_lo = finf;
        run_tan_hi = -finf;
        run_out = objects[l - 1].members.data();
        run_written = written[l - 1];
        run_capacity = expected[l - 1];
      }
      if (run_written < run_capacity) run_out[run_written] = static_cast<int>(i);
      ++run_written;
      grow_box(run_lo, run_hi, run_tan_lo, run_tan_hi, plane_point(i));
    }
    fold();
    if (written != expected) {
      for (auto& o : objects) o.members.clear();
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::int32_t c = grid.point_cell[i];
        const std::uint32_t l = c < 0 ? 0u : ff.dense[static_cast<std::size_t>(c)];
        if (l) objects[l - 1].members.push_back(static_cast<int>(i));
      }
    }
  }
  if (options.min_rise_angle_deg > 0.0 || options.max_rise_angle_deg < 180.0) {
    apply_slope_test(objects, g, plane_point, frame.to_plane(Eigen::Vector3d::Zero()).z(), options, result);
  }
  std::vector<SeeThrough> support_of(objects.size());
  if (support != nullptr && support->plane_points != nullptr && options.max_see_through < 1.0) {
    support_of = apply_support_test(objects, g, *support, options, result);
  }
  if (options.merge_gap_m > 0.0 && objects.size() > 1) merge_components(objects, g, cells_per, support_of, options, result);
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < objects.size(); ++k) {
    Obstacle& o = objects[k];
    o.voxels = cells_per[k];
    o.support = support_of[k];
    if (g.moments[k].n > 0) o.rise = g.moments[k].fit();
    o.point_count = static_cast<int>(o.members.size());
    if (o.members.empty()) continue;  // merged into another component
    if (o.point_count < options.min_points) {
      ++result.rejected_small;
      continue;
    }
    o.member_points.resize(o.members.size());
    // Accumulated in locals (not in the object's members, which would chain every iteration through memory).
    // The extents of float inputs are taken in float: the same values as in double, for half the work.
    // With the grid's plane points the plane-frame extents are g.lo[k] / g.hi[k], the same minima and maxima
    // of the same floats, kept up to date through the slices' trimming and the merges.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3f min_camera = Eigen::Vector3f::Constant(finf), max_camera = Eigen::Vector3f::Constant(-finf);
    Eigen::Vector3d min_plane = g.lo[k].cast<double>(), max_plane = g.hi[k].cast<double>();
    if (!have_plane_points) {
      min_plane = Eigen::Vector3d::Constant(inf);
      max_plane = Eigen::Vector3d::Constant(-inf);
    }
    double nearest2 = inf;
    for (std::size_t m = 0; m < o.members.size(); ++m) {
      const auto idx = static_cast<std::size_t>(o.members[m]);
      const Point3f& pf = points[idx];
      o.member_points[m] = pf;
      const Eigen::Vector3d p = pf.cast<double>();
      sum += p;
      min_camera = min_camera.cwiseMin(pf);
      max_camera = max_camera.cwiseMax(pf);
      if (!have_plane_points) {
        const Eigen::Vector3d q = frame.to_plane(p);
        min_plane = min_plane.cwiseMin(q);
        max_plane = max_plane.cwiseMax(q);
      }
      nearest2 = std::min(nearest2, p.squaredNorm());
    }
    o.min_camera = min_camera.cast<double>();
    o.max_camera = max_camera.cast<double>();
    o.min_plane = min_plane;
    o.max_plane = max_plane;
    BaseWindow window;
    const double base_level =
        support != nullptr && support->water_level != nullptr ? support->water_level->level_at(o.min_plane.y()) : 0.0;
    if (options.max_base_height_m > 0.0 && o.min_plane.z() - base_level > options.max_base_height_m) {
      // Floating: a false match, unless the matcher saw a nearer object below it that hides its base
      // (unseen_base.hpp).
      bool hidden = false;
      if (options.min_hidden_below > 0.0 && support != nullptr && support->matched != nullptr) {
        window = base_window(o.min_plane.x(), o.max_plane.x(), o.min_plane.y(), o.min_plane.z(), frame,
                             *support->matched);
        if (window.pixels >= options.min_window_px) {
          const double near_z = static_cast<double>(o.min_camera.z());
          const double margin = options.see_through_tolerance_m + 3.0 * support->depth_spread_per_m2 * near_z * near_z;
          window.nearer = nearer_pixels(window, *support->matched, near_z - margin);
          hidden = window.nearer_fraction() >= options.min_hidden_below;
        }
      }
      if (!hidden) {
        ++result.rejected_floating;
        continue;
      }
      o.base_hidden = true;
      o.min_plane.z() = 0.0;
      ++result.kept_hidden_base;
    }
    o.centre = sum / o.point_count;
    const Eigen::Vector3d c_plane = frame.to_plane(o.centre);
    o.view_bearing_rad = std::atan2(c_plane.x(), c_plane.y());
    // The view frame turns about the up axis (view_from_plane): its height is the plane frame's (with
    // a hidden base, 0 as min_plane.z), and only lateral and forward are turned, as the matrix would.
    const double cb = std::cos(o.view_bearing_rad), sb = std::sin(o.view_bearing_rad);
    Eigen::Vector3d min_view(inf, inf, o.min_plane.z()), max_view(-inf, -inf, o.max_plane.z());
    for (int idx : o.members) {
      const Eigen::Vector3d q = have_plane_points ? grid.plane_points[static_cast<std::size_t>(idx)].cast<double>()
                                                  : frame.to_plane(points[static_cast<std::size_t>(idx)].cast<double>());
      grow_view_extents(q, cb, sb, min_view, max_view);
    }
    o.min_view = min_view;
    o.max_view = max_view;
    o.range_m = std::sqrt(nearest2);
    o.centre_range_m = o.centre.norm();
    result.obstacles.push_back(std::move(o));
  }
  std::stable_sort(result.obstacles.begin(), result.obstacles.end(),
                   [](const Obstacle& a, const Obstacle& b) { return a.range_m < b.range_m; });
  return result;
}

void bin_support_sample(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& tangents, std::size_t bins,
                        SupportInput& support, std::vector<Eigen::Vector3f>& binned, std::vector<std::uint8_t>& scratch) {
  if (bins < 1 || bins > 256) throw std::invalid_argument("bin_support_sample: bins must be in [1, 256], got " + std::to_string(bins));
  if (tangents.size() != points.size()) throw std::invalid_argument("bin_support_sample: one tangent per point expected");
  const std::size_t n = points.size();
  // The tangents' range in four independent chains (one min and one max chain would wait on each other).
  constexpr std::size_t kLanes = 4;
  std::array<float, kLanes> lo, hi;
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  std::size_t i0 = 0;
  for (; i0 + kLanes <= n; i0 += kLanes)
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      lo[lane] = std::min(lo[lane], tangents[i0 + lane]);
      hi[lane] = std::max(hi[lane], tangents[i0 + lane]);
    }
  for (; i0 < n; ++i0) {
    lo[0] = std::min(lo[0], tangents[i0]);
    hi[0] = std::max(hi[0], tangents[i0]);
  }
  const float tmin = *std::min_element(lo.begin(), lo.end()), tmax = *std::max_element(hi.begin(), hi.end());
  support.bin_start.assign(bins + 1, 0);
  binned.resize(n);
  if (n == 0) return;
  support.tangent_min = tmin;
  support.bin_width = std::max(1e-6f, (tmax - tmin) / static_cast<float>(bins)) * 1.0001f;
  support.bins_per_tangent = 1.0f / support.bin_width;
  // Four interleaved counting sorts (point i in lane i % 4): neighbouring points of a cloud mostly share
  // a bin, and one counter per bin would chain every increment through memory.
  scratch.resize(n);
  std::vector<std::array<std::uint32_t, kLanes>> next(bins, std::array<std::uint32_t, kLanes>{});
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = support.bin_of(tangents[i]);
    scratch[i] = static_cast<std::uint8_t>(b);
    ++next[b][i % kLanes];
  }
  std::uint32_t start = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    support.bin_start[b] = start;
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      const std::uint32_t c = next[b][lane];
      next[b][lane] = start;  // now the lane's next slot in bin b
      start += c;
    }
  }
  support.bin_start[bins] = start;
  // The writes go to 4 x 256 places at once, too many for the hardware prefetcher, and the destination
  // was last touched a frame ago: each stream's next cache line is prefetched, which halves the time
  // of this loop on a cold buffer (bench_surface_pcl's per-stage table).
  Eigen::Vector3f* out = binned.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t slot = next[scratch[i]][i % kLanes]++;
#if defined(__GNUC__)
    __builtin_prefetch(out + std::min<std::size_t>(slot + 8, n - 1), 1, 3);
#endif
    out[slot] = points[i];
  }
}

SeeThrough see_through(double tan_lo, double tan_hi, double far_m, double low_m,
                       const std::vector<Eigen::Vector3f>& plane_points, double camera_height_m, double beyond_m) {
  return see_through(tan_lo, tan_hi, far_m, low_m, plane_points.data(), plane_points.data() + plane_points.size(),
                     camera_height_m, beyond_m);
}

SeeThrough see_through(double tan_lo, double tan_hi, double far_m, double low_m, const Eigen::Vector3f* begin,
                       const Eigen::Vector3f* end, double camera_height_m, double beyond_m) {
  SeeThrough st;
  const auto y_far = static_cast<float>(far_m);
  if (!(y_far > 0.0f) || !(tan_lo <= tan_hi)) return st;
  const auto hc = static_cast<float>(camera_height_m);
  const auto z_top = static_cast<float>(low_m);
  const auto t0 = static_cast<float>(tan_lo), t1 = static_cast<float>(tan_hi);
  const auto y_beyond = static_cast<float>(far_m + beyond_m);
  // Branch-free, so that the compiler vectorises it: every test is evaluated for every point and the
  // counts add the results. The same float operations as one test after the other, hence the same
  // counts (for forward <= 0.05 the quotients may be inf or NaN, but that point is masked out).
  const auto n = static_cast<std::size_t>(end - begin);
  const float* p = begin->data();
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed points");
  int rays = 0, beyond = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = p[3 * i], y = p[3 * i + 1], zq = p[3 * i + 2];
    const float t = x / y;
    const float z = hc + (zq - hc) * (y_far / y);
    const bool on_ray = (y > 0.05f) & (t >= t0) & (t <= t1) & (z >= 0.0f) & (z <= z_top);
    rays += on_ray;
    beyond += on_ray & (y > y_beyond);
  }
  st.rays = rays;
  st.beyond = beyond;
  return st;
}

}  // namespace tidewatch::surface
