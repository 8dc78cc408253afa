#include "tidewatch/sim/underwater_world.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace tidewatch::sim {

namespace {

constexpr double kEps = 1e-12;

// ---- procedural textures: deterministic hashing and value noise ----------------------------------

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  std::uint32_t h = seed * 0x9E3779B1u;
  h ^= static_cast<std::uint32_t>(x) * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(y) * 0xC2B2AE3Du;
  h = (h << 17) | (h >> 15);
  h ^= static_cast<std::uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
inline double unit(std::uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }

// Trilinear value noise in [0, 1].
double value_noise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy),
             iz = static_cast<std::int32_t>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  auto lerp = [](double u, double v, double t) { return u + (v - u) * t; };
  if (tz == 0.0) {  // on a lattice plane (the seabed): 2D noise, four corners
    const double a = unit(hash3(ix, iy, iz, seed)), b = unit(hash3(ix + 1, iy, iz, seed));
    const double c0 = unit(hash3(ix, iy + 1, iz, seed)), d = unit(hash3(ix + 1, iy + 1, iz, seed));
    return lerp(lerp(a, b, tx), lerp(c0, d, tx), ty);
  }
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = unit(hash3(ix + a, iy + b, iz + d, seed));
  const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
  const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
  return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

// Seabed reflectance at q: the white pool floor, or mottled sediment mud with stones.
Eigen::Vector3d seabed_albedo(const Seabed& seabed, const Eigen::Vector3d& q) {
  if (seabed.style == Seabed::Style::White) {
    return seabed.albedo_bgr * (0.97 + 0.06 * value_noise(q * 3.0, 7u));
  }
  // Sediment: mottled mud (2D noise: the seabed is a plane) plus one possible stone per 0.7 m cell.
  Eigen::Vector3d a = seabed.albedo_bgr * (0.6 + 0.8 * value_noise(Eigen::Vector3d(q.x() * 1.7, q.y() * 1.7, 0.0), 11u));
  constexpr double kCell = 0.7;
  const double fx = std::floor(q.x() / kCell), fy = std::floor(q.y() / kCell);
  const std::uint32_t h = hash3(static_cast<std::int32_t>(fx), static_cast<std::int32_t>(fy), 0, 23u);
  if ((h & 3u) != 0u) {  // 3 of 4 cells have a stone
    const double cx = (fx + 0.3 + 0.4 * unit(hash3(static_cast<std::int32_t>(fx), 1, 5, h))) * kCell;
    const double cy = (fy + 0.3 + 0.4 * unit(hash3(static_cast<std::int32_t>(fy), 2, 9, h))) * kCell;
    const double r = kCell * (0.12 + 0.16 * unit(h * 2654435761u));
    const double dx = q.x() - cx, dy = q.y() - cy;
    if (dx * dx + dy * dy < r * r) {
      const double shade = 0.3 + 1.2 * unit(h ^ 0xA5A5A5A5u);
      a = Eigen::Vector3d(0.05, 0.06, 0.07) * shade;
    }
  }
  return a;
}

// ---- ray casting helpers -----------------------------------------------------------------------------

// Distance along the ray to the seabed plane (0 when starting below it), +inf if it is not hit.
inline double seabed_distance(const Seabed& seabed, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if (!seabed.enabled) return kInfinity;
  if (o.z() <= seabed.z_m) return 0.0;
  if (d.z() < -kEps) return (seabed.z_m - o.z()) / d.z();
  return kInfinity;
}

// The part [s_in, s_out] of the ray (s_out <= max_s) whose xy projection lies over the grid rectangle;
// false when it misses the rectangle.
bool clip_to_grid(const UnderwaterWorld::Grid& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                  double* s_in, double* s_out) {
  *s_in = 0.0;
  *s_out = max_s;
  const double lo[2] = {g.x0_m, g.y0_m}, hi[2] = {g.x0_m + g.nx * g.cell_m, g.y0_m + g.ny * g.cell_m};
  for (int a = 0; a < 2; ++a) {
    const double oa = o[a], da = d[a];
    if (std::abs(da) < kEps) {
      if (oa < lo[a] || oa > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - oa) / da, t1 = (hi[a] - oa) / da;
    if (t0 > t1) std::swap(t0, t1);
    *s_in = std::max(*s_in, t0);
    *s_out = std::min(*s_out, t1);
  }
  return *s_in <= *s_out;
}

int grid_column(const UnderwaterWorld::Grid& g, double x_m) {
  return std::clamp(static_cast<int>(std::floor((x_m - g.x0_m) / g.cell_m)), 0, g.nx - 1);
}
int grid_row(const UnderwaterWorld::Grid& g, double y_m) {
  return std::clamp(static_cast<int>(std::floor((y_m - g.y0_m) / g.cell_m)), 0, g.ny - 1);
}

// Visits the grid cells the ray's xy projection crosses over [s_in, s_out], nearest first (a 2D DDA).
// visit(cell) tests the cell's primitives and returns the nearest hit distance so far; the walk stops once
// that hit lies within the cells already visited.
template <class Visit>
void walk_grid(const UnderwaterWorld::Grid& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double s_in,
               double s_out, Visit visit) {
  const Eigen::Vector3d p = o + s_in * d;
  int cx = grid_column(g, p.x());
  int cy = grid_row(g, p.y());
  const int step_x = d.x() > 0.0 ? 1 : -1, step_y = d.y() > 0.0 ? 1 : -1;
  const bool move_x = std::abs(d.x()) >= kEps, move_y = std::abs(d.y()) >= kEps;
  double next_x = move_x ? (g.x0_m + (cx + (step_x > 0 ? 1 : 0)) * g.cell_m - o.x()) / d.x() : kInfinity;
  double next_y = move_y ? (g.y0_m + (cy + (step_y > 0 ? 1 : 0)) * g.cell_m - o.y()) / d.y() : kInfinity;
  const double delta_x = move_x ? g.cell_m / std::abs(d.x()) : kInfinity;
  const double delta_y = move_y ? g.cell_m / std::abs(d.y()) : kInfinity;
  while (true) {
    const double best = visit(static_cast<std::size_t>(cy) * g.nx + cx);
    const double cell_exit = std::min(next_x, next_y);
    if (best <= cell_exit || cell_exit >= s_out) break;
    if (next_x < next_y) {
      cx += step_x;
      next_x += delta_x;
      if (cx < 0 || cx >= g.nx) break;
    } else {
      cy += step_y;
      next_y += delta_y;
      if (cy < 0 || cy >= g.ny) break;
    }
  }
}

}  // namespace

// ---- construction: the grid ---------------------------------------------------------------------------

UnderwaterWorld::UnderwaterWorld(std::vector<Primitive> primitives, Seabed seabed, double surface_z_m)
    : primitives_(std::move(primitives)), seabed_(seabed), surface_z_m_(surface_z_m) {
  build_grid();
}

void UnderwaterWorld::build_grid() {
  yaw_cos_.resize(primitives_.size());
  yaw_sin_.resize(primitives_.size());
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    yaw_cos_[i] = std::cos(primitives_[i].yaw_rad);
    yaw_sin_[i] = std::sin(primitives_[i].yaw_rad);
  }
  grid_ = Grid{};
  if (primitives_.empty()) return;
  Eigen::Vector3d lo_all = Eigen::Vector3d::Constant(kInfinity), hi_all = -lo_all;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes(primitives_.size());
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    primitives_[i].bounds(&boxes[i].first, &boxes[i].second);
    lo_all = lo_all.cwiseMin(boxes[i].first);
    hi_all = hi_all.cwiseMax(boxes[i].second);
  }
  Grid& g = grid_;
  const double extent = std::max(hi_all.x() - lo_all.x(), hi_all.y() - lo_all.y());
  // Cells of at most 2 m (finer for small worlds such as the pool), and at most 1024 per axis.
  g.cell_m = std::max({0.25, std::min(2.0, extent / 8.0), extent / 1024.0});
  g.x0_m = lo_all.x();
  g.y0_m = lo_all.y();
  g.nx = std::max(1, static_cast<int>(std::ceil((hi_all.x() - lo_all.x()) / g.cell_m)) + 1);
  g.ny = std::max(1, static_cast<int>(std::ceil((hi_all.y() - lo_all.y()) / g.cell_m)) + 1);
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(g.nx) * g.ny);
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const int x0 = grid_column(g, boxes[i].first.x()), x1 = grid_column(g, boxes[i].second.x());
    const int y0 = grid_row(g, boxes[i].first.y()), y1 = grid_row(g, boxes[i].second.y());
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<std::size_t>(y) * g.nx + x].push_back(static_cast<int>(i));
  }
  g.cell_start.resize(cells.size() + 1);
  g.cell_start[0] = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    g.cell_items.insert(g.cell_items.end(), cells[k].begin(), cells[k].end());
    g.cell_start[k + 1] = static_cast<int>(g.cell_items.size());
  }
}

// ---- ray casting ------------------------------------------------------------------------------------

// The nearest surface found so far along one ray.
struct UnderwaterWorld::NearestHit {
  double distance_m;  ///< the nearest hit so far; max_distance_m before any
  bool found = false;
  Hit* hit;           ///< filled in as the nearest hit changes (optional)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< scratch for the primitive tests

  // Starts a ray: resets `hit` and tests the seabed.
  NearestHit(const Seabed& seabed, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* h, double max_distance_m)
      : distance_m(max_distance_m), hit(h) {
    if (hit) {
      hit->primitive = -1;
      hit->seabed = false;
      hit->normal = Eigen::Vector3d::UnitZ();
    }
    const double sb = seabed_distance(seabed, o, d);
    if (sb < kInfinity && sb <= distance_m) {
      distance_m = sb;
      found = true;
      if (hit) hit->seabed = true;
    }
  }

  // Completes `hit` and returns the distance (+inf when nothing was hit).
  double finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    if (hit) {
      if (found) {
        hit->distance_m = distance_m;
        hit->point_m = o + distance_m * d;
      } else {
        hit->distance_m = kInfinity;
        hit->primitive = -1;
        hit->seabed = false;
      }
    }
    return found ? distance_m : kInfinity;
  }
};

void UnderwaterWorld::test_primitive(int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                     NearestHit& nearest) const {
  const auto k = static_cast<std::size_t>(i);
  const double s =
      intersect(primitives_[k], yaw_cos_[k], yaw_sin_[k], o, d, nearest.distance_m, nearest.hit ? &nearest.normal : nullptr);
  if (s < nearest.distance_m || (!nearest.found && s < kInfinity && s <= nearest.distance_m)) {
    nearest.distance_m = s;
    nearest.found = true;
    if (nearest.hit) {
      nearest.hit->primitive = i;
      nearest.hit->seabed = false;
      nearest.hit->normal = nearest.normal;
    }
  }
}

double UnderwaterWorld::cast_candidates(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const int* candidates,
                                        int count, Hit* hit, double max_distance, const float* lower_bounds) const {
  NearestHit nearest(seabed_, o, d, hit, max_distance);
  for (int k = 0; k < count; ++k) {
    if (lower_bounds && lower_bounds[k] > nearest.distance_m) break;
    test_primitive(candidates[k], o, d, nearest);
  }
  return nearest.finish(o, d);
}

double UnderwaterWorld::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit,
                             double max_distance) const {
  NearestHit nearest(seabed_, o, d, hit, max_distance);
  double s_in = 0.0, s_out = 0.0;
  if (grid_.nx > 0 && clip_to_grid(grid_, o, d, nearest.distance_m, &s_in, &s_out)) {
    walk_grid(grid_, o, d, s_in, s_out, [&](std::size_t cell) {
      for (int j = grid_.cell_start[cell]; j < grid_.cell_start[cell + 1]; ++j) {
        test_primitive(grid_.cell_items[static_cast<std::size_t>(j)], o, d, nearest);
      }
      return nearest.distance_m;
    });
  }
  return nearest.finish(o, d);
}

// ---- clearance and appearance ----------------------------------------------------------------------

double UnderwaterWorld::clearance_m(const Eigen::Vector3d& p) const {
  double best = kInfinity;
  if (seabed_.enabled) best = p.z() - seabed_.z_m;
  for (const auto& prim : primitives_) best = std::min(best, signed_distance(prim, p));
  return best;
}

bool UnderwaterWorld::collides(const Eigen::Vector3d& centre, double radius_m) const {
  return clearance_m(centre) <= radius_m;
}

int UnderwaterWorld::nearest(const Eigen::Vector3d& p, double* distance_m) const {
  double best = kInfinity;
  int index = -1;
  if (seabed_.enabled) best = p.z() - seabed_.z_m;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const double s = signed_distance(primitives_[i], p);
    if (s < best) {
      best = s;
      index = static_cast<int>(i);
    }
  }
  if (distance_m) *distance_m = best;
  return index;
}

Eigen::Vector3d UnderwaterWorld::albedo_at(const Hit& hit, bool textured) const {
  if (hit.seabed) return textured ? seabed_albedo(seabed_, hit.point_m) : seabed_.albedo_bgr;
  if (hit.primitive < 0) return Eigen::Vector3d::Zero();
  const Primitive& p = primitives_[static_cast<std::size_t>(hit.primitive)];
  if (p.texture_amplitude <= 0.0 || !textured) return p.albedo_bgr;
  const double n = value_noise(hit.point_m * 2.3, static_cast<std::uint32_t>(hit.primitive) * 31u + 3u);
  return p.albedo_bgr * (1.0 + p.texture_amplitude * (2.0 * n - 1.0));
}

nlohmann::json to_json(const UnderwaterWorld& world) {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json prims = json::array();
  for (const auto& p : world.primitives()) prims.push_back(to_json(p));
  const Seabed& s = world.seabed();
  return json{{"frame", "x forward, y left, z up (metres)"},
              {"surface_z_m", world.surface_z_m()},
              {"seabed",
               {{"enabled", s.enabled},
                {"z_m", s.z_m},
                {"style", s.style == Seabed::Style::White ? "white" : "sediment"},
                {"albedo_bgr", vec(s.albedo_bgr)}}},
              {"start_m", vec(world.start_m)},
              {"goal_m", vec(world.goal_m)},
              {"extent_m", {{"x", {world.x_min_m, world.x_max_m}}, {"y", {world.y_min_m, world.y_max_m}}}},
              {"primitives", std::move(prims)}};
}

}  // namespace tidewatch::sim
