#include "tidewatch/sim/underwater_renderer.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace tidewatch::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kTile = 16;  // screen tile side for the per-frame candidate lists

std::string three(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return "[" + s + "]";
}

// Counter-based 64-bit mixer (splitmix64 finaliser): deterministic per (seed, frame, pixel), thread-safe.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
// Approximately standard-normal number from 20 random bits: sum of four 5-bit uniforms (Irwin-Hall),
// centred and scaled to unit variance (tails bounded at +-3.3 sigma; 125 levels, plenty for 8-bit noise).
// One 64-bit hash gives the three channels of a pixel.
inline float gaussian_from_bits(std::uint64_t h) {
  const int s = static_cast<int>(h & 31u) + static_cast<int>((h >> 5) & 31u) + static_cast<int>((h >> 10) & 31u) +
                static_cast<int>((h >> 15) & 31u);
  // Mean 4 * 15.5 = 62, variance 4 * (32^2 - 1) / 12 = 341.
  return (static_cast<float>(s) - 62.0f) * 0.054153f;
}
inline double unit01(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

// Sine to about 1e-3 (parabolic approximation with one correction step): enough for a caustic pattern and
// several times cheaper than std::sin.
inline double fast_sin(double x) {
  constexpr double kTwoPi = 2.0 * kPi;
  x -= kTwoPi * std::floor(x / kTwoPi + 0.5);  // [-pi, pi)
  const double y = (4.0 / kPi) * x - (4.0 / (kPi * kPi)) * x * std::abs(x);
  return 0.225 * (y * std::abs(y) - y) + y;
}
}  // namespace

// ---- config -------------------------------------------------------------------------------------

void UnderwaterSimConfig::describe(ParamList& l) {
  l.add("seed", &seed, 0, 2147483647, "1", "seed of scene, path, particles and sensor noise");
  l.add("frames", &frames, 0, 100000000, "1", "frames the stream yields; 0 = endless");
  l.add("width_px", &width_px, 16, 4096, "px", "image width (paper: 640x360)");
  l.add("height_px", &height_px, 9, 4096, "px", "image height");
  l.add("hfov_deg", &hfov_deg, 10.0, 150.0, "deg", "horizontal field of view of the pinhole camera");
  l.add("speed_mps", &speed_mps, 0.0, 5.0, "m/s", "camera speed along the corridor path");
  l.add("frame_rate_hz", &frame_rate_hz, 1.0, 240.0, "Hz", "frame rate; stream time of frame i is i / rate");
  l.add("look_around_deg", &look_around_deg, 0.0, 80.0, "deg", "amplitude of the slow yaw sweep about the heading");
  l.add("look_around_period_s", &look_around_period_s, 1.0, 600.0, "s", "period of the yaw sweep");
  l.add("eta_bgr_per_m", &eta_bgr_per_m, 0.0, 5.0, 3, 3, "1/m", "attenuation coefficient eta per channel B, G, R (Eq. 2)");
  l.add("global_light_bgr", &global_light_bgr, 0.0, 1.0, 3, 3, "1",
        "veiling (global) light A per channel B, G, R as a fraction of full scale (Eq. 3-4)");
  l.add("illumination", &illumination, 0.0, 10.0, "1", "sunlight just below the surface (J = albedo * light)");
  l.add("ambient_fraction", &ambient_fraction, 0.0, 1.0, "1", "diffuse share of the light (reaches surfaces facing down)");
  l.add("flicker_amplitude", &flicker_amplitude, 0.0, 0.9, "1", "relative amplitude of the global light flicker");
  l.add("flicker_period_s", &flicker_period_s, 0.05, 1000.0, "s", "main period of the flicker");
  l.add("caustics_amplitude", &caustics_amplitude, 0.0, 1.0, "1", "relative amplitude of caustics on upward surfaces");
  l.add("caustics_scale_m", &caustics_scale_m, 0.05, 20.0, "m", "spatial period of the caustic pattern");
  l.add("caustics_period_s", &caustics_period_s, 0.05, 1000.0, "s", "temporal period of the caustic pattern");
  l.add("caustics_depth_m", &caustics_depth_m, 0.1, 1000.0, "m", "caustics fade as exp(-depth below surface / this)");
  l.add("particles", &particles, "draw suspended particles (marine snow)");
  l.add("particle_density_per_m3", &particle_density_per_m3, 0.0, 200.0, "1/m^3", "particles per cubic metre");
  l.add("particle_max_range_m", &particle_max_range_m, 0.1, 20.0, "m", "particles farther than this are not drawn");
  l.add("particle_radius_m", &particle_radius_m, 0.0005, 0.1, "m", "particle blob radius");
  l.add("particle_albedo", &particle_albedo, 0.0, 1.0, "1", "particle reflectance (all channels)");
  l.add("particle_sink_mps", &particle_sink_mps, 0.0, 1.0, "m/s", "particle sinking speed");
  l.add("noise_sigma_dn", &noise_sigma_dn, 0.0, 50.0, "DN", "std-dev of additive sensor noise, 8-bit levels");
  l.add("free_distance_m", &free_distance_m, 0.1, 1000.0, "m",
        "ground truth: a pixel is free when its ray hits nothing within this distance");
  l.add("max_range_m", &max_range_m, 1.0, 10000.0, "m", "rays are cast this far; beyond, range_m is +inf");
  l.add("altitude_m", &altitude_m, 0.3, 100.0, "m", "mean camera height above the seabed");
  l.add("water_depth_m", &water_depth_m, 0.5, 200.0, "m", "seabed depth below the surface");
  l.add("seabed", &seabed, "render a seabed plane");
  l.add("pillar_density_per_100m2", &pillar_density_per_100m2, 0.0, 50.0, "1/100m^2", "pillars per 100 m^2");
  l.add("rock_density_per_100m2", &rock_density_per_100m2, 0.0, 50.0, "1/100m^2", "rock clusters per 100 m^2");
  l.add("wall_spacing_m", &wall_spacing_m, 0.0, 1000.0, "m", "mean distance between cross walls (0 = none)");
  l.add("gap_width_m", &gap_width_m, 0.5, 50.0, "m", "width of the gap on the path in each cross wall");
  l.add("side_wall_offset_m", &side_wall_offset_m, 0.0, 100.0, "m", "canyon walls either side of the path (0 = none)");
  l.add("path_clearance_m", &path_clearance_m, 0.2, 50.0, "m", "no obstacle closer than this to the camera path");
  l.add("bright_fraction", &bright_fraction, 0.0, 1.0, "1", "share of obstacles bright in every channel");
  l.add("chunk_length_m", &chunk_length_m, 10.0, 10000.0, "m", "the endless field is generated in chunks this long");
}

void UnderwaterSimConfig::validate() const {
  auto fail = [](const std::string& m) { throw ConfigError(m); };
  if (eta_bgr_per_m.size() != 3) fail("eta_bgr_per_m = " + three(eta_bgr_per_m) + ": expected 3 values (B, G, R)");
  if (global_light_bgr.size() != 3) {
    fail("global_light_bgr = " + three(global_light_bgr) + ": expected 3 values (B, G, R)");
  }
  if (altitude_m >= water_depth_m) {
    fail("altitude_m = " + std::to_string(altitude_m) + " must be below water_depth_m = " +
         std::to_string(water_depth_m) + " (the camera must be under water)");
  }
  if (gap_width_m <= 2.0 * path_clearance_m && wall_spacing_m > 0.0) {
    fail("gap_width_m = " + std::to_string(gap_width_m) + " must exceed 2 * path_clearance_m = " +
         std::to_string(2.0 * path_clearance_m) + " (the camera passes through the gaps)");
  }
  if (free_distance_m > max_range_m) {
    fail("free_distance_m = " + std::to_string(free_distance_m) + " must not exceed max_range_m = " +
         std::to_string(max_range_m));
  }
}

RandomFieldOptions UnderwaterSimConfig::field_options(double x_begin_m, double x_end_m) const {
  RandomFieldOptions o;
  o.x_begin_m = x_begin_m;
  o.x_end_m = x_end_m;
  o.surface_z_m = 0.0;
  o.seabed_z_m = -water_depth_m;
  o.seabed = seabed;
  o.path_clearance_m = path_clearance_m;
  o.pillar_density_per_100m2 = pillar_density_per_100m2;
  o.rock_density_per_100m2 = rock_density_per_100m2;
  o.wall_spacing_m = wall_spacing_m;
  o.gap_width_m = gap_width_m;
  o.side_wall_offset_m = side_wall_offset_m;
  o.bright_fraction = bright_fraction;
  o.path = CorridorPath::from_seed(static_cast<std::uint64_t>(seed), -water_depth_m + altitude_m);
  // Keep the vertical swing inside the water column.
  o.path.z_amplitude_m = std::min(o.path.z_amplitude_m, 0.3 * std::min(altitude_m, water_depth_m - altitude_m));
  return o;
}

// ---- camera -------------------------------------------------------------------------------------

Eigen::Matrix3d CameraPose::rotation() const {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

UnderwaterRenderer::UnderwaterRenderer(const UnderwaterSimConfig& config) : config_(config) {
  config_.validate();
  focal_px_ = 0.5 * config_.width_px / std::tan(0.5 * config_.hfov_deg * kPi / 180.0);
}

Eigen::Vector3d UnderwaterRenderer::pixel_ray_body(double u, double v) const {
  return Eigen::Vector3d(focal_px_, 0.5 * config_.width_px - (u + 0.5), 0.5 * config_.height_px - (v + 0.5))
      .normalized();
}

// ---- rendering ----------------------------------------------------------------------------------

namespace {

// The camera of one frame: pose and pinhole intrinsics.
struct View {
  Eigen::Matrix3d R;   // body to world
  Eigen::Matrix3d Rt;  // world to body
  Eigen::Vector3d cam;
  double f, cx, cy;
  int w, h;

  // Pixel coordinates of a body-frame point in front of the camera (b.x() > 0).
  void project(const Eigen::Vector3d& b, double* u, double* v) const {
    *u = cx - f * b.y() / b.x();
    *v = cy - f * b.z() / b.x();
  }
};

// The light of one frame (Eq. 2-4): attenuation, flickering veiling light, caustics.
struct Lighting {
  std::array<double, 3> eta;
  double flicker;
  std::array<double, 3> A;  // veiling light, flicker included
  double k_caustic, w_caustic;
  double surface_z;
  double texture_max_m;  // beyond this the untextured mean albedo is used
};

Lighting frame_lighting(const UnderwaterSimConfig& c, double time_s, double surface_z) {
  Lighting l;
  l.eta = {c.eta_bgr_per_m[0], c.eta_bgr_per_m[1], c.eta_bgr_per_m[2]};
  l.flicker = 1.0 + c.flicker_amplitude * (0.7 * std::sin(2.0 * kPi * time_s / c.flicker_period_s) +
                                           0.3 * std::sin(2.0 * kPi * time_s / (0.37 * c.flicker_period_s) + 1.3));
  l.A = {l.flicker * c.global_light_bgr[0], l.flicker * c.global_light_bgr[1], l.flicker * c.global_light_bgr[2]};
  l.k_caustic = 2.0 * kPi / c.caustics_scale_m;
  l.w_caustic = 2.0 * kPi / c.caustics_period_s;
  l.surface_z = surface_z;
  // Beyond this distance t < 0.14 in every channel: the albedo texture (+-30% of a dark albedo) changes
  // the image by about 1 DN or less, so the untextured mean albedo is used.
  const double min_eta = *std::min_element(l.eta.begin(), l.eta.end());
  l.texture_max_m = min_eta > 0.0 ? 2.0 / min_eta : kInfinity;
  return l;
}

// ---- scene: which primitives each screen tile can see -------------------------------------------------

// Per kTile x kTile screen tile, the primitives whose bounding box projects onto it, with a lower bound of
// their distance from the camera, nearest first, so a ray can stop early.
struct TileLists {
  int tiles_x = 0, tiles_y = 0;
  std::vector<std::vector<int>> index;
  std::vector<std::vector<float>> bound_m;
};

// The tile range [tx0, tx1] x [ty0, ty1] covered by the box lo..hi; false when it is out of view.
bool tiles_of_box(const View& view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int tiles_x, int tiles_y,
                  int* tx0, int* tx1, int* ty0, int* ty1) {
  double u0 = kInfinity, u1 = -kInfinity, v0 = kInfinity, v1 = -kInfinity;
  int in_front = 0;
  bool straddles = false;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d b = view.Rt * (corner - view.cam);
    if (b.x() <= 1e-3) {
      straddles = true;
      continue;
    }
    ++in_front;
    double u, v;
    view.project(b, &u, &v);
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  if (in_front == 0) return false;  // entirely behind the camera
  *tx0 = 0, *tx1 = tiles_x - 1, *ty0 = 0, *ty1 = tiles_y - 1;
  if (straddles) return true;  // partly behind the camera: every tile
  if (u1 < -1.0 || v1 < -1.0 || u0 > view.w + 1.0 || v0 > view.h + 1.0) return false;
  *tx0 = std::clamp(static_cast<int>(std::floor((u0 - 1.0) / kTile)), 0, tiles_x - 1);
  *tx1 = std::clamp(static_cast<int>(std::floor((u1 + 1.0) / kTile)), 0, tiles_x - 1);
  *ty0 = std::clamp(static_cast<int>(std::floor((v0 - 1.0) / kTile)), 0, tiles_y - 1);
  *ty1 = std::clamp(static_cast<int>(std::floor((v1 + 1.0) / kTile)), 0, tiles_y - 1);
  return true;
}

TileLists cull_to_tiles(const UnderwaterWorld& world, const View& view, double max_range_m) {
  const int tiles_x = (view.w + kTile - 1) / kTile, tiles_y = (view.h + kTile - 1) / kTile;
  std::vector<std::vector<std::pair<float, int>>> tiles(static_cast<std::size_t>(tiles_x) * tiles_y);
  const auto& prims = world.primitives();
  for (std::size_t i = 0; i < prims.size(); ++i) {
    Eigen::Vector3d lo, hi;
    prims[i].bounds(&lo, &hi);
    const Eigen::Vector3d nearest = view.cam.cwiseMax(lo).cwiseMin(hi);
    const double lower_bound = (nearest - view.cam).norm();
    if (lower_bound > max_range_m) continue;
    const auto bound = static_cast<float>(lower_bound * (1.0 - 1e-6) - 1e-6);  // round down
    int tx0, tx1, ty0, ty1;
    if (!tiles_of_box(view, lo, hi, tiles_x, tiles_y, &tx0, &tx1, &ty0, &ty1)) continue;
    for (int ty = ty0; ty <= ty1; ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) {
        tiles[static_cast<std::size_t>(ty) * tiles_x + tx].emplace_back(bound, static_cast<int>(i));
      }
  }
  TileLists out;
  out.tiles_x = tiles_x;
  out.tiles_y = tiles_y;
  out.index.resize(tiles.size());
  out.bound_m.resize(tiles.size());
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    std::sort(tiles[k].begin(), tiles[k].end());
    for (const auto& [b, i] : tiles[k]) {
      out.bound_m[k].push_back(b);
      out.index[k].push_back(i);
    }
  }
  return out;
}

// ---- tracing: a ray per pixel and the image formation model (Eq. 2-4) ---------------------------------

// Linear intensity of a surface hit at distance d (Eq. 4 with the radiance J of the lit, textured surface).
inline cv::Vec3f shade_hit(const UnderwaterWorld& world, const Hit& hit, double d, const Lighting& l,
                           const UnderwaterSimConfig& c, double time_s) {
  const Eigen::Vector3d albedo = world.albedo_at(hit, d < l.texture_max_m);
  const double depth_below = std::max(0.0, l.surface_z - hit.point_m.z());
  const double up = std::max(0.0, hit.normal.z());
  const double shade = c.ambient_fraction + (1.0 - c.ambient_fraction) * up;
  double caustic = 1.0;
  if (c.caustics_amplitude > 0.0 && up > 0.0) {
    const double x = hit.point_m.x(), y = hit.point_m.y();
    const double pattern = fast_sin(l.k_caustic * (x + 0.5 * y) + l.w_caustic * time_s) *
                           fast_sin(l.k_caustic * (0.8 * y - 0.6 * x) - 0.7 * l.w_caustic * time_s);
    caustic += c.caustics_amplitude * up * std::exp(-depth_below / c.caustics_depth_m) * pattern;
  }
  const double light = c.illumination * shade * caustic;
  cv::Vec3f px;
  for (int ch = 0; ch < 3; ++ch) {
    const float J = static_cast<float>(albedo[ch] * light) *
                    std::exp(static_cast<float>(-l.eta[ch] * depth_below));  // scene radiance
    const float t = std::exp(static_cast<float>(-l.eta[ch] * d));            // transmission t_r (Eq. 2)
    px[ch] = static_cast<float>(l.flicker) * J * t + static_cast<float>(l.A[ch]) * (1.0f - t);  // Eq. 4
  }
  return px;
}

// Casts every pixel's ray through its tile's candidates: range, free mask and linear radiance.
void trace_pixels(const UnderwaterWorld& world, const View& view, const TileLists& tiles, const Lighting& l,
                  const UnderwaterSimConfig& c, double time_s, UnderwaterFrame& out, cv::Mat& radiance) {
  const cv::Vec3f open_water(static_cast<float>(l.A[0]), static_cast<float>(l.A[1]), static_cast<float>(l.A[2]));
  cv::parallel_for_(cv::Range(0, tiles.tiles_y), [&](const cv::Range& rows) {
    Hit hit;
    for (int ty = rows.start; ty < rows.end; ++ty) {
      const int v_end = std::min(view.h, (ty + 1) * kTile);
      for (int v = ty * kTile; v < v_end; ++v) {
        float* range_row = out.range_m.ptr<float>(v);
        std::uint8_t* free_row = out.free_mask.ptr<std::uint8_t>(v);
        cv::Vec3f* rad_row = radiance.ptr<cv::Vec3f>(v);
        for (int u = 0; u < view.w; ++u) {
          const std::size_t tile = static_cast<std::size_t>(ty) * tiles.tiles_x + u / kTile;
          const Eigen::Vector3d dir = view.R * Eigen::Vector3d(view.f, view.cx - (u + 0.5), view.cy - (v + 0.5)).normalized();
          const double d = world.cast_candidates(view.cam, dir, tiles.index[tile].data(),
                                                 static_cast<int>(tiles.index[tile].size()), &hit, c.max_range_m,
                                                 tiles.bound_m[tile].data());
          if (!(d < kInfinity)) {
            range_row[u] = std::numeric_limits<float>::infinity();
            free_row[u] = 255;
            rad_row[u] = open_water;
            continue;
          }
          range_row[u] = static_cast<float>(d);
          free_row[u] = d > c.free_distance_m ? 255 : 0;
          rad_row[u] = shade_hit(world, hit, d, l, c, time_s);
        }
      }
    }
  });
}

// ---- drawing: marine snow and the sensor -----------------------------------------------------------------

// One particle at world point p, distance dist (body frame b): a Gaussian blob of its Eq. 4 intensity,
// hidden behind nearer surfaces.
void splat_particle(const View& view, const Lighting& l, const UnderwaterSimConfig& c, const Eigen::Vector3d& p,
                    const Eigen::Vector3d& b, double dist, const cv::Mat& range_m, cv::Mat& radiance) {
  double u, v;
  view.project(b, &u, &v);
  const double sigma = std::max(0.6, view.f * c.particle_radius_m / b.x());
  const int rad = static_cast<int>(std::ceil(2.5 * sigma));
  if (u < -rad || v < -rad || u > view.w + rad || v > view.h + rad) return;
  const double depth_below = std::max(0.0, l.surface_z - p.z());
  std::array<float, 3> ip{};
  for (int ch = 0; ch < 3; ++ch) {
    const double J = c.particle_albedo * c.illumination * std::exp(-l.eta[ch] * depth_below);
    const double t = std::exp(-l.eta[ch] * dist);
    ip[ch] = static_cast<float>(l.flicker * J * t + l.A[ch] * (1.0 - t));
  }
  const int ui = static_cast<int>(std::floor(u)), vi = static_cast<int>(std::floor(v));
  for (int yy = std::max(0, vi - rad); yy <= std::min(view.h - 1, vi + rad); ++yy) {
    for (int xx = std::max(0, ui - rad); xx <= std::min(view.w - 1, ui + rad); ++xx) {
      if (range_m.at<float>(yy, xx) < dist) continue;  // behind a surface
      const double du = xx + 0.5 - u, dv = yy + 0.5 - v;
      const float a = static_cast<float>(std::exp(-(du * du + dv * dv) / (2.0 * sigma * sigma)));
      if (a < 0.02f) continue;
      cv::Vec3f& q = radiance.at<cv::Vec3f>(yy, xx);
      for (int ch = 0; ch < 3; ++ch) q[ch] = q[ch] * (1.0f - a) + ip[ch] * a;
    }
  }
}

// Marine snow: particles in 1 m world cells around the camera, drifting and sinking, seeded per cell.
void draw_marine_snow(const View& view, const Lighting& l, const UnderwaterSimConfig& c, double time_s,
                      const cv::Mat& range_m, cv::Mat& radiance) {
  const Eigen::Vector3d& cam = view.cam;
  const double reach = c.particle_max_range_m;
  const int x0 = static_cast<int>(std::floor(cam.x() - reach)), x1 = static_cast<int>(std::floor(cam.x() + reach));
  const int y0 = static_cast<int>(std::floor(cam.y() - reach)), y1 = static_cast<int>(std::floor(cam.y() + reach));
  const int z0 = static_cast<int>(std::floor(cam.z() - reach)), z1 = static_cast<int>(std::floor(cam.z() + reach));
  const std::uint64_t pseed = mix64(static_cast<std::uint64_t>(c.seed) * 0x51ED27ULL + 17);
  const int whole = static_cast<int>(std::floor(c.particle_density_per_m3));
  const double frac = c.particle_density_per_m3 - whole;
  for (int gz = z0; gz <= z1; ++gz) {
    for (int gy = y0; gy <= y1; ++gy) {
      for (int gx = x0; gx <= x1; ++gx) {
        std::uint64_t hc = mix64(pseed ^ mix64(static_cast<std::uint64_t>(static_cast<std::int64_t>(gx)) * 73856093ULL ^
                                               static_cast<std::uint64_t>(static_cast<std::int64_t>(gy)) * 19349663ULL ^
                                               static_cast<std::uint64_t>(static_cast<std::int64_t>(gz)) * 83492791ULL));
        const int n = whole + (unit01(hc) < frac ? 1 : 0);
        for (int m = 0; m < n; ++m) {
          const std::uint64_t h1 = mix64(hc + 3 * m + 1), h2 = mix64(hc + 3 * m + 2), h3 = mix64(hc + 3 * m + 3);
          const double phase = 2.0 * kPi * unit01(h3);
          double px = unit01(h1) + 0.05 * std::sin(0.5 * time_s + phase);
          double py = unit01(h2) + 0.05 * std::cos(0.4 * time_s + phase);
          double pz = unit01(h3 * 0x9E3779B97F4A7C15ULL) - c.particle_sink_mps * time_s;
          px -= std::floor(px);
          py -= std::floor(py);
          pz -= std::floor(pz);
          const Eigen::Vector3d p(gx + px, gy + py, gz + pz);
          if (p.z() > l.surface_z) continue;
          const Eigen::Vector3d b = view.Rt * (p - cam);
          const double dist = b.norm();
          if (b.x() < 0.05 || dist > reach) continue;
          splat_particle(view, l, c, p, b, dist, range_m, radiance);
        }
      }
    }
  }
}

// Additive sensor noise (seeded per frame and pixel) and 8-bit quantisation.
cv::Mat quantise(const cv::Mat& radiance, const UnderwaterSimConfig& c, int index) {
  const int w = radiance.cols, h = radiance.rows;
  cv::Mat bgr(h, w, CV_8UC3);
  const float sigma = static_cast<float>(c.noise_sigma_dn);
  const std::uint64_t nseed = mix64(mix64(static_cast<std::uint64_t>(c.seed)) ^ static_cast<std::uint64_t>(index));
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const cv::Vec3f* rad_row = radiance.ptr<cv::Vec3f>(v);
      cv::Vec3b* dst = bgr.ptr<cv::Vec3b>(v);
      for (int u = 0; u < w; ++u) {
        const std::uint64_t bits = sigma > 0.0f ? mix64(nseed + static_cast<std::uint64_t>(v) * w + u) : 0;
        for (int ch = 0; ch < 3; ++ch) {
          float value = rad_row[u][ch] * 255.0f;
          if (sigma > 0.0f) value += sigma * gaussian_from_bits(bits >> (20 * ch));
          dst[u][ch] = static_cast<std::uint8_t>(std::clamp(value, 0.0f, 255.0f) + 0.5f);
        }
      }
    }
  });
  return bgr;
}

}  // namespace

UnderwaterFrame UnderwaterRenderer::render(const UnderwaterWorld& world, const CameraPose& pose, int index,
                                           double time_s) const {
  const UnderwaterSimConfig& c = config_;
  const Eigen::Matrix3d R = pose.rotation();
  const View view{R, R.transpose(), pose.position_m, focal_px_, 0.5 * c.width_px, 0.5 * c.height_px, c.width_px,
                  c.height_px};
  const Lighting lighting = frame_lighting(c, time_s, world.surface_z_m());

  UnderwaterFrame out;
  out.index = index;
  out.time_s = time_s;
  out.pose = pose;
  out.range_m.create(c.height_px, c.width_px, CV_32F);
  out.free_mask.create(c.height_px, c.width_px, CV_8U);
  cv::Mat radiance(c.height_px, c.width_px, CV_32FC3);  // linear intensity in [0, 1+] per channel B, G, R

  // 1. Scene: per screen tile, the primitives it can see. 2. Tracing: a ray per pixel and Eq. 4.
  const TileLists tiles = cull_to_tiles(world, view, c.max_range_m);
  trace_pixels(world, view, tiles, lighting, c, time_s, out, radiance);
  // 3. Drawing: marine snow over the traced image, then the sensor's noise and quantisation.
  if (c.particles && c.particle_density_per_m3 > 0.0) draw_marine_snow(view, lighting, c, time_s, out.range_m, radiance);
  out.bgr = quantise(radiance, c, index);
  return out;
}

}  // namespace tidewatch::sim
