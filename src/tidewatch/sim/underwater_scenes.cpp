// The seeded scene generators of UnderwaterWorld: the corridor field of the synthetic stream, the obstacle
// courses and the paper's pool. Each generator runs named placement steps on one random engine; the steps
// draw their numbers in a fixed order (one statement per draw), so a seed always gives the same scene.
#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>
#include <utility>

#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Rng = std::mt19937_64;

double uniform01(Rng& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (salt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

int poisson_count(Rng& rng, double mean) {
  if (mean <= 0.0) return 0;
  std::poisson_distribution<int> d(mean);
  return d(rng);
}

// ---- pieces every scene uses -------------------------------------------------------------------------

// Albedo palette (B, G, R): most surfaces have a dark G or B channel, as the UDCP prior assumes.
Eigen::Vector3d draw_albedo(Rng& rng, double bright_fraction) {
  if (uniform01(rng) < bright_fraction) {
    const double v = 0.45 + 0.3 * uniform01(rng);  // pale sandstone / painted concrete: bright in every channel
    return Eigen::Vector3d(v * 0.95, v, v * 1.05);
  }
  static const Eigen::Vector3d kPalette[] = {
      {0.04, 0.06, 0.08},  // dark rock
      {0.06, 0.07, 0.07},  // basalt
      {0.03, 0.16, 0.10},  // green algae (B dark)
      {0.04, 0.10, 0.20},  // brown kelp (B dark)
      {0.05, 0.09, 0.40},  // red/orange coral (B dark)
      {0.22, 0.04, 0.20},  // purple sponge (G dark)
      {0.08, 0.10, 0.11},  // fouled concrete
      {0.04, 0.45, 0.55},  // yellow sponge: bright, but B dark
      {0.35, 0.06, 0.55},  // pink coral: bright, but G dark
  };
  constexpr int kColours = static_cast<int>(sizeof(kPalette) / sizeof(kPalette[0]));
  const int k = static_cast<int>(uniform01(rng) * kColours) % kColours;
  return kPalette[k] * (0.8 + 0.4 * uniform01(rng));
}

// A rock: 1-3 partly buried spheres of one albedo around xy on the seabed.
void add_rock_cluster(std::vector<Primitive>& out, Rng& rng, const Eigen::Vector2d& xy, double seabed_z,
                      double bright_fraction) {
  const Eigen::Vector3d albedo = draw_albedo(rng, bright_fraction);
  const int n = 1 + static_cast<int>(uniform01(rng) * 3.0);
  const double r0 = 0.4 + 1.0 * uniform01(rng);
  for (int k = 0; k < n; ++k) {
    const double r = r0 * (k == 0 ? 1.0 : 0.5 + 0.4 * uniform01(rng));
    const double a = 2.0 * kPi * uniform01(rng);
    Eigen::Vector2d off = Eigen::Vector2d::Zero();
    if (k > 0) off = Eigen::Vector2d(std::cos(a), std::sin(a)) * r0 * (0.5 + 0.5 * uniform01(rng));
    const double z = seabed_z + r * (0.1 + 0.5 * uniform01(rng));  // partly buried
    out.push_back(Primitive::sphere(Eigen::Vector3d(xy.x() + off.x(), xy.y() + off.y(), z), r, albedo, "rock"));
  }
}

// A point drawn uniformly over x in [x0_m, x0_m + length_m) and |y - centre_y(x)| < half_width_m (x first).
template <class CentreY>
Eigen::Vector2d draw_point(Rng& rng, double x0_m, double length_m, double half_width_m, CentreY centre_y) {
  const double x = x0_m + length_m * uniform01(rng);
  const double y = centre_y(x) + half_width_m * (2.0 * uniform01(rng) - 1.0);
  return {x, y};
}

// Rock clusters with the given mean count, each at draw_point(...).
template <class CentreY>
void scatter_rocks(std::vector<Primitive>& out, Rng& rng, double mean_count, double x0_m, double length_m,
                   double half_width_m, CentreY centre_y, double seabed_z_m, double bright_fraction) {
  const int n = poisson_count(rng, mean_count);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d xy = draw_point(rng, x0_m, length_m, half_width_m, centre_y);
    add_rock_cluster(out, rng, xy, seabed_z_m, bright_fraction);
  }
}

// ---- the corridor field (random_field) ---------------------------------------------------------------

// Smallest distance from a primitive to the path, sampled every 0.25 m of x around the primitive.
double distance_to_path(const Primitive& p, const CorridorPath& path, double margin) {
  Eigen::Vector3d lo, hi;
  p.bounds(&lo, &hi);
  double best = kInfinity;
  for (double x = lo.x() - margin; x <= hi.x() + margin; x += 0.25) {
    best = std::min(best, signed_distance(p, path.at(x)));
  }
  return best;
}

// Canyon walls either side of the path, in segments with occasional openings; some narrows close to it.
void add_canyon_walls(std::vector<Primitive>& out, Rng& rng, const RandomFieldOptions& o) {
  const CorridorPath& path = o.path;
  const double full_height = o.surface_z_m - o.seabed_z_m;
  for (int side = -1; side <= 1; side += 2) {
    double x = o.x_begin_m;
    while (x < o.x_end_m) {
      const double seg = 5.0 + 7.0 * uniform01(rng);
      if (uniform01(rng) < 0.8) {
        const double xm = x + 0.5 * seg;
        const Eigen::Vector3d c = path.at(xm);
        // Usually a canyon wall at about side_wall_offset_m; sometimes a narrows right beside the path.
        const bool narrows = uniform01(rng) < 0.3;
        const double offset = narrows ? o.path_clearance_m + 0.8 + 0.8 * uniform01(rng)
                                      : o.side_wall_offset_m + 1.5 * uniform01(rng) + 0.6;
        const double heading = path.heading_rad(xm);
        const double top = o.seabed_z_m + full_height * (0.55 + 0.45 * uniform01(rng));
        const double h = 0.5 * (top - o.seabed_z_m);
        const Eigen::Vector3d centre(xm - side * offset * std::sin(heading), c.y() + side * offset * std::cos(heading),
                                     o.seabed_z_m + h);
        out.push_back(Primitive::box(centre, Eigen::Vector3d(0.5 * seg, 0.6, h), heading,
                                     draw_albedo(rng, o.bright_fraction), "wall"));
      }
      x += seg;
    }
  }
}

// Cross walls at random spacing, each with a gap of gap_width_m centred on the path.
void add_path_gap_walls(std::vector<Primitive>& out, Rng& rng, const RandomFieldOptions& o) {
  const double full_height = o.surface_z_m - o.seabed_z_m;
  double x = o.x_begin_m + o.wall_spacing_m * (0.3 + 0.7 * uniform01(rng));
  while (x < o.x_end_m) {
    const double yc = o.path.at(x).y();
    const double half_gap = 0.5 * o.gap_width_m;
    const double top = o.seabed_z_m + full_height * (0.7 + 0.3 * uniform01(rng));
    const double h = 0.5 * (top - o.seabed_z_m);
    const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
    const double span = o.half_width_m;
    for (int side = -1; side <= 1; side += 2) {
      const double y_in = yc + side * half_gap, y_out = yc + side * span;
      out.push_back(Primitive::box(Eigen::Vector3d(x, 0.5 * (y_in + y_out), o.seabed_z_m + h),
                                   Eigen::Vector3d(0.3, 0.5 * std::abs(y_out - y_in), h), 0.0, albedo, "wall"));
    }
    x += o.wall_spacing_m * (0.6 + 0.8 * uniform01(rng));
  }
}

// Pillars scattered over the field: most reach the surface, the rest stop part of the way up.
void scatter_field_pillars(std::vector<Primitive>& out, Rng& rng, const RandomFieldOptions& o, double area_m2) {
  const double full_height = o.surface_z_m - o.seabed_z_m;
  const int n = poisson_count(rng, o.pillar_density_per_100m2 * area_m2 / 100.0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d xy = draw_point(rng, o.x_begin_m, o.x_end_m - o.x_begin_m, o.half_width_m,
                                          [&](double x) { return o.path.at(x).y(); });
    const double r = 0.2 + 0.6 * uniform01(rng);
    const double height = uniform01(rng) < 0.7 ? full_height + 0.5 : full_height * (0.3 + 0.6 * uniform01(rng));
    out.push_back(Primitive::cylinder(xy, o.seabed_z_m - 0.2, height + 0.2, r, draw_albedo(rng, o.bright_fraction),
                                      "pillar"));
  }
}

// The obstacles that keep path_clearance_m from the path.
std::vector<Primitive> keep_path_clear(std::vector<Primitive> candidates, const RandomFieldOptions& o) {
  std::vector<Primitive> kept;
  kept.reserve(candidates.size());
  for (auto& p : candidates) {
    if (distance_to_path(p, o.path, o.path_clearance_m + 1.0) >= o.path_clearance_m) kept.push_back(std::move(p));
  }
  return kept;
}

// ---- the obstacle course (course) ----------------------------------------------------------------------

// Geometry every step of a course shares.
struct CourseLayout {
  Eigen::Vector3d start_m, goal_m;
  double full_height_m;               // seabed to surface
  double wall_half_height_m, wall_centre_z_m;  // walls from the seabed to 0.5 m above the surface
  double x_lo_m, x_hi_m;              // the channel, from behind the start to beyond the goal
  double inner_lo_m, inner_hi_m;      // where obstacles are placed: start_clearance_m from start and goal

  explicit CourseLayout(const CourseOptions& o)
      : start_m(0.0, 0.0, o.cruise_z_m),
        goal_m(o.length_m, 0.0, o.cruise_z_m),
        full_height_m(o.surface_z_m - o.seabed_z_m),
        wall_half_height_m(0.5 * (full_height_m + 0.5)),
        wall_centre_z_m(o.seabed_z_m + wall_half_height_m),
        x_lo_m(-3.0),
        x_hi_m(o.length_m + 3.0),
        inner_lo_m(o.start_clearance_m),
        inner_hi_m(o.length_m - o.start_clearance_m) {}
};

void check_course_options(const CourseOptions& o) {
  if (!(o.length_m > 2.0 * o.start_clearance_m) || !(o.half_width_m > o.vehicle_radius_m + o.gap_width_m * 0.5) ||
      !(o.surface_z_m > o.cruise_z_m && o.cruise_z_m > o.seabed_z_m) || !(o.gap_width_m > 2.0 * o.vehicle_radius_m)) {
    throw std::invalid_argument("UnderwaterWorld::course: expected length_m > 2 start_clearance_m, "
                                "seabed_z_m < cruise_z_m < surface_z_m, gap_width_m > 2 vehicle_radius_m and "
                                "half_width_m > vehicle_radius_m + gap_width_m / 2");
  }
}

// The channel: side walls at +-half_width_m and a back wall behind the start.
void add_channel(std::vector<Primitive>& out, const CourseOptions& o, const CourseLayout& l) {
  const Eigen::Vector3d side_albedo(0.05, 0.07, 0.09);
  for (int side = -1; side <= 1; side += 2) {
    out.push_back(Primitive::box(Eigen::Vector3d(0.5 * (l.x_lo_m + l.x_hi_m), side * (o.half_width_m + 0.5), l.wall_centre_z_m),
                                 Eigen::Vector3d(0.5 * (l.x_hi_m - l.x_lo_m), 0.5, l.wall_half_height_m), 0.0, side_albedo,
                                 "side_wall"));
  }
  out.push_back(Primitive::box(Eigen::Vector3d(l.x_lo_m - 0.5, 0.0, l.wall_centre_z_m),
                               Eigen::Vector3d(0.5, o.half_width_m + 1.0, l.wall_half_height_m), 0.0, side_albedo,
                               "back_wall"));
}

// walls_with_gaps cross walls, one per equal share of the course, each with one gap at a random y.
void add_gap_walls(std::vector<Primitive>& out, Rng& rng, const CourseOptions& o, const CourseLayout& l) {
  for (int k = 0; k < o.walls_with_gaps; ++k) {
    const double x =
        l.inner_lo_m + (l.inner_hi_m - l.inner_lo_m) * (k + 0.2 + 0.6 * uniform01(rng)) / std::max(1, o.walls_with_gaps);
    const double half_gap = 0.5 * o.gap_width_m;
    const double yc = (o.half_width_m - half_gap - 0.2) * (2.0 * uniform01(rng) - 1.0);
    const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
    const double y_edges[2][2] = {{-o.half_width_m, yc - half_gap}, {yc + half_gap, o.half_width_m}};
    for (const auto& e : y_edges) {
      if (e[1] - e[0] < 0.05) continue;
      out.push_back(Primitive::box(Eigen::Vector3d(x, 0.5 * (e[0] + e[1]), l.wall_centre_z_m),
                                   Eigen::Vector3d(0.3, 0.5 * (e[1] - e[0]), l.wall_half_height_m), 0.0, albedo, "wall"));
    }
  }
}

// dead_ends U-shaped pockets open towards the start: a back wall and two side walls each.
void add_dead_ends(std::vector<Primitive>& out, Rng& rng, const CourseOptions& o, const CourseLayout& l) {
  for (int k = 0; k < o.dead_ends; ++k) {
    const double w = 2.0 + 1.5 * uniform01(rng);
    const double depth = 2.0 + 2.0 * uniform01(rng);
    const double xb = l.inner_lo_m + depth + (l.inner_hi_m - l.inner_lo_m - depth) * uniform01(rng);
    const double yc = (o.half_width_m - 0.5 * w - 0.5) * (2.0 * uniform01(rng) - 1.0);
    const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
    out.push_back(Primitive::box(Eigen::Vector3d(xb, yc, l.wall_centre_z_m),
                                 Eigen::Vector3d(0.25, 0.5 * w + 0.25, l.wall_half_height_m), 0.0, albedo, "dead_end"));
    for (int side = -1; side <= 1; side += 2) {
      out.push_back(Primitive::box(Eigen::Vector3d(xb - 0.5 * depth, yc + side * 0.5 * w, l.wall_centre_z_m),
                                   Eigen::Vector3d(0.5 * depth, 0.2, l.wall_half_height_m), 0.0, albedo, "dead_end"));
    }
  }
}

// Pillars (all reaching above the surface) and rock clusters over the inner part of the channel.
void scatter_course_obstacles(std::vector<Primitive>& out, Rng& rng, const CourseOptions& o, const CourseLayout& l) {
  const double length = l.inner_hi_m - l.inner_lo_m;
  const double area = length * 2.0 * o.half_width_m;
  const auto on_axis = [](double) { return 0.0; };
  const int n_pillars = poisson_count(rng, o.pillar_density_per_100m2 * area / 100.0);
  for (int k = 0; k < n_pillars; ++k) {
    const Eigen::Vector2d xy = draw_point(rng, l.inner_lo_m, length, o.half_width_m, on_axis);
    const Eigen::Vector3d albedo = draw_albedo(rng, o.bright_fraction);
    const double radius = 0.2 + 0.5 * uniform01(rng);
    out.push_back(Primitive::cylinder(xy, o.seabed_z_m - 0.2, l.full_height_m + 0.7, radius, albedo, "pillar"));
  }
  scatter_rocks(out, rng, o.rock_density_per_100m2 * area / 100.0, l.inner_lo_m, length, o.half_width_m, on_axis,
                o.seabed_z_m, o.bright_fraction);
}

// The obstacles at least start_clearance_m from the start and the goal.
std::vector<Primitive> keep_start_and_goal_clear(std::vector<Primitive> candidates, const CourseOptions& o,
                                                 const CourseLayout& l) {
  std::vector<Primitive> kept;
  for (auto& p : candidates) {
    if (signed_distance(p, l.start_m) >= o.start_clearance_m && signed_distance(p, l.goal_m) >= o.start_clearance_m) {
      kept.push_back(std::move(p));
    }
  }
  return kept;
}

// Breadth-first search on a 2D grid at height z: can a sphere of `radius` get from start to goal?
bool passable(const UnderwaterWorld& w, const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double x_lo,
              double x_hi, double y_lo, double y_hi, double radius) {
  constexpr double kRes = 0.1;
  const int nx = static_cast<int>(std::ceil((x_hi - x_lo) / kRes)) + 1;
  const int ny = static_cast<int>(std::ceil((y_hi - y_lo) / kRes)) + 1;
  std::vector<signed char> state(static_cast<std::size_t>(nx) * ny, -1);  // -1 unknown, 0 blocked, 1 free, 2 seen
  auto idx = [&](int x, int y) { return static_cast<std::size_t>(y) * nx + x; };
  auto free_at = [&](int x, int y) {
    signed char& s = state[idx(x, y)];
    if (s < 0) s = w.clearance_m(Eigen::Vector3d(x_lo + x * kRes, y_lo + y * kRes, start.z())) > radius ? 1 : 0;
    return s == 1;
  };
  auto cell_of = [&](const Eigen::Vector3d& p, int* x, int* y) {
    *x = std::clamp(static_cast<int>(std::lround((p.x() - x_lo) / kRes)), 0, nx - 1);
    *y = std::clamp(static_cast<int>(std::lround((p.y() - y_lo) / kRes)), 0, ny - 1);
  };
  int sx, sy, gx, gy;
  cell_of(start, &sx, &sy);
  cell_of(goal, &gx, &gy);
  if (!free_at(sx, sy) || !free_at(gx, gy)) return false;
  std::deque<std::pair<int, int>> queue{{sx, sy}};
  state[idx(sx, sy)] = 2;
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    if (x == gx && y == gy) return true;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int xn = x + dx[k], yn = y + dy[k];
      if (xn < 0 || yn < 0 || xn >= nx || yn >= ny) continue;
      if (state[idx(xn, yn)] == 2 || !free_at(xn, yn)) continue;
      state[idx(xn, yn)] = 2;
      queue.emplace_back(xn, yn);
    }
  }
  return false;
}

// ---- the pool ----------------------------------------------------------------------------------------

// Up to `cones` positions on the pool floor, rejection-sampled: clear of the start and of each other.
std::vector<Eigen::Vector2d> place_cones(const PoolOptions& o, const Eigen::Vector3d& start) {
  Rng rng(mix_seed(o.seed, 7));
  std::vector<Eigen::Vector2d> placed;
  for (int attempt = 0; attempt < 1000 && static_cast<int>(placed.size()) < o.cones; ++attempt) {
    const double r = (o.radius_m - 0.35) * std::sqrt(uniform01(rng));
    const double a = 2.0 * kPi * uniform01(rng);
    const Eigen::Vector2d xy(r * std::cos(a), r * std::sin(a));
    if ((xy - start.head<2>()).norm() < 0.45) continue;
    bool ok = true;
    for (const auto& q : placed) ok = ok && (xy - q).norm() > 0.5;
    if (!ok) continue;
    placed.push_back(xy);
  }
  return placed;
}

}  // namespace

// ---- corridor path ---------------------------------------------------------------------------------------

CorridorPath CorridorPath::from_seed(std::uint64_t seed, double z_m) {
  std::mt19937_64 rng(seed ^ 0x5EEDC0FFEEULL);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  CorridorPath p;
  p.z_m = z_m;
  p.phase_rad = phase(rng);
  p.phase2_rad = phase(rng);
  p.z_phase_rad = phase(rng);
  return p;
}

Eigen::Vector3d CorridorPath::at(double x) const {
  const double y = amplitude_m * std::sin(2.0 * kPi * x / wavelength_m + phase_rad) +
                   amplitude2_m * std::sin(2.0 * kPi * x / wavelength2_m + phase2_rad);
  const double z = z_m + z_amplitude_m * std::sin(2.0 * kPi * x / z_wavelength_m + z_phase_rad);
  return {x, y, z};
}

double CorridorPath::heading_rad(double x) const {
  const double dy = amplitude_m * 2.0 * kPi / wavelength_m * std::cos(2.0 * kPi * x / wavelength_m + phase_rad) +
                    amplitude2_m * 2.0 * kPi / wavelength2_m * std::cos(2.0 * kPi * x / wavelength2_m + phase2_rad);
  return std::atan(dy);
}

double CorridorPath::climb_rad(double x) const {
  return std::atan(z_amplitude_m * 2.0 * kPi / z_wavelength_m *
                   std::cos(2.0 * kPi * x / z_wavelength_m + z_phase_rad));
}

// ---- the generators ----------------------------------------------------------------------------------------

UnderwaterWorld UnderwaterWorld::random_field(std::uint64_t seed, const RandomFieldOptions& o) {
  if (!(o.x_end_m > o.x_begin_m) || !(o.half_width_m > 0.0) || !(o.surface_z_m > o.seabed_z_m)) {
    throw std::invalid_argument("UnderwaterWorld::random_field: expected x_end_m > x_begin_m, half_width_m > 0, "
                                "surface_z_m > seabed_z_m");
  }
  Rng rng(mix_seed(seed, 1));
  const double length = o.x_end_m - o.x_begin_m;
  const double area = length * 2.0 * o.half_width_m;
  std::vector<Primitive> candidates;
  if (o.side_wall_offset_m > 0.0) add_canyon_walls(candidates, rng, o);
  if (o.wall_spacing_m > 0.0) add_path_gap_walls(candidates, rng, o);
  scatter_field_pillars(candidates, rng, o, area);
  scatter_rocks(candidates, rng, o.rock_density_per_100m2 * area / 100.0, o.x_begin_m, length, o.half_width_m,
                [&](double x) { return o.path.at(x).y(); }, o.seabed_z_m, o.bright_fraction);

  Seabed seabed;
  seabed.enabled = o.seabed;
  seabed.z_m = o.seabed_z_m;
  UnderwaterWorld world(keep_path_clear(std::move(candidates), o), seabed, o.surface_z_m);
  world.start_m = o.path.at(o.x_begin_m);
  world.goal_m = o.path.at(o.x_end_m);
  world.x_min_m = o.x_begin_m;
  world.x_max_m = o.x_end_m;
  world.y_min_m = -o.half_width_m - o.path.amplitude_m - o.path.amplitude2_m;
  world.y_max_m = -world.y_min_m;
  return world;
}

UnderwaterWorld UnderwaterWorld::course(std::uint64_t seed, const CourseOptions& o) {
  check_course_options(o);
  const CourseLayout layout(o);
  // Seeded attempts until one leaves a path of vehicle_radius_m from start to goal.
  for (int attempt = 0; attempt < 200; ++attempt) {
    Rng rng(mix_seed(seed, 1000 + attempt));
    std::vector<Primitive> prims;
    add_channel(prims, o, layout);
    add_gap_walls(prims, rng, o, layout);
    add_dead_ends(prims, rng, o, layout);
    scatter_course_obstacles(prims, rng, o, layout);

    Seabed seabed;
    seabed.z_m = o.seabed_z_m;
    UnderwaterWorld world(keep_start_and_goal_clear(std::move(prims), o, layout), seabed, o.surface_z_m);
    world.start_m = layout.start_m;
    world.goal_m = layout.goal_m;
    world.x_min_m = layout.x_lo_m;
    world.x_max_m = layout.x_hi_m;
    world.y_min_m = -o.half_width_m - 1.0;
    world.y_max_m = o.half_width_m + 1.0;
    if (passable(world, layout.start_m, layout.goal_m, 0.0, o.length_m, -o.half_width_m, o.half_width_m,
                 o.vehicle_radius_m)) {
      return world;
    }
  }
  throw std::runtime_error("UnderwaterWorld::course: no passable course in 200 attempts; lower the obstacle "
                           "densities or widen gap_width_m");
}

UnderwaterWorld UnderwaterWorld::pool(const PoolOptions& o) {
  if (!(o.radius_m > 0.5 && o.depth_m > 0.1 && o.wall_thickness_m > 0.0 && o.cones >= 0)) {
    throw std::invalid_argument("UnderwaterWorld::pool: expected radius_m > 0.5, depth_m > 0.1, wall_thickness_m > 0");
  }
  const Eigen::Vector3d white(0.85, 0.85, 0.85);
  std::vector<Primitive> prims;
  Primitive wall = Primitive::tube(Eigen::Vector2d::Zero(), -o.depth_m - 0.1, o.depth_m + 0.3, o.radius_m,
                                   o.radius_m + o.wall_thickness_m, white, "pool_wall");
  wall.texture_amplitude = 0.03;
  prims.push_back(wall);
  const Eigen::Vector3d start(-0.6 * o.radius_m, 0.0, -0.5 * o.depth_m);
  const Eigen::Vector3d goal(0.6 * o.radius_m, 0.0, -0.5 * o.depth_m);
  for (const Eigen::Vector2d& xy : place_cones(o, start)) {
    Primitive cone = Primitive::cone(Eigen::Vector3d(xy.x(), xy.y(), -o.depth_m), o.cone_base_radius_m,
                                     o.cone_height_m, Eigen::Vector3d(0.04, 0.30, 0.90), "cone");
    cone.texture_amplitude = 0.05;
    prims.push_back(cone);
  }
  Seabed floor;
  floor.z_m = -o.depth_m;
  floor.style = Seabed::Style::White;
  floor.albedo_bgr = white;
  UnderwaterWorld world(std::move(prims), floor, 0.0);
  world.start_m = start;
  world.goal_m = goal;
  world.x_min_m = world.y_min_m = -o.radius_m - o.wall_thickness_m;
  world.x_max_m = world.y_max_m = o.radius_m + o.wall_thickness_m;
  return world;
}

// ---- options -------------------------------------------------------------------------------------------

void CourseOptions::describe(ParamList& list) {
  list.add("length_m", &length_m, 5.0, 1000.0, "m", "start at x = 0, goal at x = length_m");
  list.add("half_width_m", &half_width_m, 1.0, 100.0, "m", "side walls at y = +-half_width_m");
  list.add("seabed_z_m", &seabed_z_m, -100.0, -0.5, "m", "seabed height");
  list.add("cruise_z_m", &cruise_z_m, -100.0, -0.1, "m", "start and goal height");
  list.add("pillar_density_per_100m2", &pillar_density_per_100m2, 0.0, 50.0, "1/100m^2", "pillars");
  list.add("rock_density_per_100m2", &rock_density_per_100m2, 0.0, 50.0, "1/100m^2", "rock clusters");
  list.add("walls_with_gaps", &walls_with_gaps, 0, 20, "1", "cross walls with one gap each");
  list.add("gap_width_m", &gap_width_m, 0.5, 20.0, "m", "gap width in a cross wall");
  list.add("dead_ends", &dead_ends, 0, 20, "1", "U-shaped pockets open towards the start");
  list.add("vehicle_radius_m", &vehicle_radius_m, 0.05, 5.0, "m", "passable path radius guaranteed");
  list.add("bright_fraction", &bright_fraction, 0.0, 1.0, "1",
           "share of obstacles bright in every channel (they break the UDCP prior)");
}

void PoolOptions::describe(ParamList& list) {
  list.add("radius_m", &radius_m, 0.5, 50.0, "m", "pool radius (paper: 1.5 m)");
  list.add("depth_m", &depth_m, 0.2, 20.0, "m", "water depth (paper: 0.5 m)");
  list.add("cones", &cones, 0, 50, "1", "traffic cones on the floor");
}

}  // namespace tidewatch::sim
