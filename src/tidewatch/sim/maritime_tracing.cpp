#include "tidewatch/sim/maritime_tracing.hpp"

#include <algorithm>
#include <cmath>

namespace tidewatch::sim::maritime {
namespace {

// ---- colours (BGR, linear 0..1) ----------------------------------------------------------------------
const cv::Vec3d kHaze(0.86, 0.82, 0.78);
const cv::Vec3d kZenith(0.78, 0.52, 0.30);
const cv::Vec3d kWater(0.42, 0.33, 0.18);
const cv::Vec3d kWaterLight(0.62, 0.55, 0.42);

/// Sun direction in W (y down): from the front left, 35 degrees high.
const Eigen::Vector3d kSunUp = Eigen::Vector3d(-0.4, -0.57, 0.72).normalized();

/// Ray / sphere: nearest t > t_min, or inf.
double intersect_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return kInf;
  const double s = std::sqrt(disc);
  const double t0 = -b - s;
  if (t0 > 1e-6) return t0;
  const double t1 = -b + s;
  return t1 > 1e-6 && cc > 0 ? t1 : kInf;
}

/// Ray / convex polytope (Kay-Kajiya clipping); returns entry t (inf when missed) and the entry normal.
double intersect_convex(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const std::vector<Eigen::Vector4d>& planes,
                        Eigen::Vector3d& normal) {
  double t_near = 0.0, t_far = kInf;
  int entry = -1;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d n = planes[i].head<3>();
    const double denom = n.dot(d);
    const double dist = n.dot(o) + planes[i][3];
    if (std::abs(denom) < 1e-12) {
      if (dist > 0) return kInf;
      continue;
    }
    const double t = -dist / denom;
    if (denom < 0) {
      if (t > t_near) {
        t_near = t;
        entry = static_cast<int>(i);
      }
    } else {
      t_far = std::min(t_far, t);
    }
    if (t_near > t_far) return kInf;
  }
  if (entry < 0) return kInf;  // origin inside: not rendered
  normal = planes[static_cast<std::size_t>(entry)].head<3>();
  return t_near;
}

double wave_and_gradient(const MaritimeScene& scene, double x, double z, double t, double& gx, double& gz) {
  double h = 0.0;
  gx = gz = 0.0;
  for (const auto& w : scene.waves) {
    double sn, cs;
    fast_sincos(w.kx * x + w.kz * z - w.omega * t + w.phase, sn, cs);
    h += w.amplitude_m * sn;
    gx += w.amplitude_m * cs * w.kx;
    gz += w.amplitude_m * cs * w.kz;
  }
  const double r2 = x * x + z * z;
  const double fade_w = 1.0 / (1.0 + r2 / (80.0 * 80.0));
  gx *= fade_w;
  gz *= fade_w;
  return h * fade_w;
}

/// Water hit: t along the ray (inf if the ray does not go down to the sea), with the surface gradient.
/// Newton steps start at `ratio` times the flat-plane distance (the previous pixel's ratio: neighbouring
/// rays hit nearby points, so one or two steps suffice) and `ratio` is updated.
double intersect_water(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& gx, double& gz,
                       double& ratio) {
  gx = gz = 0.0;
  const double h = ctx.config->camera.height_m;
  if (d.y() <= 1e-9) return kInf;
  double t = (h - o.y()) / d.y();
  if (t <= 0) return kInf;
  if (t > 150.0) return t;  // waves faded to < 1.5 cm, far below a pixel's footprint at that range
  const double t0 = t;
  t = t0 * std::clamp(ratio, 0.5, 2.0);
  for (int it = 0; it < 4; ++it) {
    const double x = o.x() + t * d.x(), z = o.z() + t * d.z();
    const double w = wave_and_gradient(*ctx.scene, x, z, ctx.time_s, gx, gz);
    const double f = o.y() + t * d.y() - h + w;  // surface at y = h - w
    double df = d.y() + gx * d.x() + gz * d.z();
    if (df < 0.3 * d.y()) df = d.y();
    const double step = f / df;
    t = std::clamp(t - step, 0.5 * t0, 2.0 * t0);
    if (std::abs(step) < 1e-3) break;  // the gradient of the last evaluation is kept for shading
  }
  ratio = t / t0;
  return t;
}

double shore_profile(double x, std::uint32_t seed) {
  return 6.0 + 14.0 * value_noise2(x / 180.0, 0.5, seed) + 4.0 * value_noise2(x / 35.0, 1.5, seed);
}

double intersect_shore(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if (!ctx.config->sea.shore || d.z() <= 1e-9) return kInf;
  const double t = (ctx.config->sea.shore_distance_m - o.z()) / d.z();
  if (t <= 0) return kInf;
  const Eigen::Vector3d p = o + t * d;
  const double height = ctx.config->camera.height_m - p.y();
  if (height < 0 || height > shore_profile(p.x(), static_cast<std::uint32_t>(ctx.config->seed) ^ 0x5a5a5a5aU)) return kInf;
  return t;
}

}  // namespace

Hit trace(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d, int u, int v, bool obstacles,
          double& gx, double& gz, double& ratio, std::uint8_t* silhouettes) {
  Hit hit;
  const double tw = intersect_water(ctx, o, d, gx, gz, ratio);
  if (tw < hit.t) {
    hit.t = tw;
    hit.label = kLabelWater;
  }
  const double ts = intersect_shore(ctx, o, d);
  if (ts < hit.t) {
    hit.t = ts;
    hit.label = kLabelShore;
  }
  const double t_background = hit.t;
  for (std::size_t k = 0; k < ctx.instances.size(); ++k) {
    const Instance& inst = ctx.instances[k];
    if (!obstacles && inst.obstacle->kind != "pier") continue;
    if (!inst.screen.contains(cv::Point(u, v))) continue;
    const Eigen::Vector3d ol = inst.Rt * (o - inst.t);
    const Eigen::Vector3d dl = inst.Rt * d;
    for (const auto& part : inst.obstacle->parts) {
      double t;
      Eigen::Vector3d n;
      if (part.type == MaritimePrimitive::Type::kSphere) {
        t = intersect_sphere(ol, dl, part.centre, part.radius_m);
        if (t < hit.t) n = (ol + t * dl - part.centre).normalized();
      } else {
        t = intersect_convex(ol, dl, part.planes, n);
      }
      if (silhouettes != nullptr && t < t_background) silhouettes[k] = 1;
      if (t < hit.t) {
        hit.t = t;
        hit.label = inst.obstacle->id;
        hit.normal = inst.R * n;
        hit.instance = &inst;
        hit.part = &part;
      }
    }
  }
  return hit;
}

cv::Vec3d sky_colour(const Eigen::Vector3d& d, std::uint32_t seed) {
  const double elevation = std::asin(std::clamp(-d.y(), -1.0, 1.0));
  cv::Vec3d c = lerp(kHaze, kZenith, smoothstep(0.0, 0.7, elevation));
  // Clouds: a function of the direction only (infinitely far: zero disparity in both views).
  if (elevation > 0) {
    const double s = 1.0 / std::max(0.05, -d.y());
    const double n = value_noise2(d.x() * s * 1.5, d.z() * s * 1.5, seed) * 0.6 +
                     value_noise2(d.x() * s * 6.0, d.z() * s * 6.0, seed + 7) * 0.4;
    c = lerp(c, cv::Vec3d(0.93, 0.93, 0.93), 0.5 * smoothstep(0.45, 0.8, n));
  }
  return c;
}

cv::Vec3d water_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double gx, double gz) {
  const auto& sea = ctx.config->sea;
  const double h = ctx.config->camera.height_m;
  const double r = std::hypot(p.x(), p.z());
  // Texture coordinates: lateral x and a log-compressed range zeta, in which one pixel covers about
  // r / f in both directions; octaves finer than ~3 pixels are faded out (no aliasing, so both views
  // see the same band-limited pattern).
  const double zeta = h * std::log1p(r / h);
  const double footprint = std::max(1e-4, r / ctx.focal);
  const auto seed = static_cast<std::uint32_t>(ctx.config->seed) * 0x27d4eb2dU;
  double acc = 0.0, weight = 0.0;
  double lambda = sea.texture_scale_m;
  for (int i = 0; i < 10 && lambda >= 0.01; ++i, lambda *= 0.5) {
    const double a = smoothstep(2.5, 5.0, lambda / footprint);
    if (a <= 0.0) break;
    const double w = a;  // equal weights: the fine octaves carry as much contrast as the coarse
    acc += w * (value_noise2(p.x() / lambda + 0.37 * i, zeta / lambda + 0.11 * i, seed + 97U * i) - 0.5);
    weight += w * w;
  }
  // Normalised to a constant variance whatever the number of octaves left (value noise: sd ~ 0.2).
  const double texture = weight > 0 ? acc / std::sqrt(weight) : 0.0;
  // Wave facets towards the sun are lighter (a view-independent shading of the surface normal).
  const Eigen::Vector3d n_up = Eigen::Vector3d(gx, -1.0, gz).normalized();
  const double facet = std::clamp(n_up.dot(kSunUp), 0.0, 1.0);
  cv::Vec3d c = lerp(kWater, kWaterLight, std::clamp(0.35 + 1.6 * (facet - 0.57), 0.0, 1.0));
  c *= std::max(0.05, 1.0 + 2.0 * sea.texture_contrast * texture);
  if (sea.glitter > 0) {
    const double lg = std::max(0.06, 3.5 * footprint);
    const double g = value_noise2(p.x() / lg, zeta / lg, seed ^ 0xabcdefU);
    const double threshold = 1.0 - 0.35 * sea.glitter;
    if (g > threshold) c += cv::Vec3d(1, 1, 1) * (0.8 * (g - threshold) / (1.0 - threshold));
  }
  return lerp(c, kHaze, 1.0 - std::exp(-r / sea.fog_distance_m));
}

cv::Vec3d shore_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double t) {
  const auto seed = static_cast<std::uint32_t>(ctx.config->seed) ^ 0x77777777U;
  const double n = value_noise2(p.x() / 4.0, p.y() / 4.0, seed) * 0.6 + value_noise2(p.x(), p.y(), seed + 1) * 0.4;
  const cv::Vec3d c = lerp(cv::Vec3d(0.18, 0.32, 0.26), cv::Vec3d(0.35, 0.45, 0.5), n);
  return lerp(c, kHaze, 1.0 - std::exp(-t / ctx.config->sea.fog_distance_m));
}

cv::Vec3d obstacle_colour(const FrameContext& ctx, const Hit& hit, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = hit.instance->Rt * (p - hit.instance->t);
  const auto seed = static_cast<std::uint32_t>(hit.instance->obstacle->id) * 0x3243f6a9U;
  const double n = 0.6 * value_noise3(local.x() / 0.12, local.y() / 0.12, local.z() / 0.12, seed) +
                   0.4 * value_noise3(local.x() / 0.04, local.y() / 0.04, local.z() / 0.04, seed + 1);
  const double lambert = std::max(0.0, hit.normal.dot(kSunUp));  // kSunUp points towards the sun
  const double shade = 0.45 + 0.55 * lambert;
  cv::Vec3d c = hit.part->colour_bgr * (shade * (0.7 + 0.6 * n));
  return lerp(c, kHaze, 1.0 - std::exp(-hit.t / ctx.config->sea.fog_distance_m));
}

std::uint32_t pixel_hash(std::uint32_t seed, int index, int view, int u, int v) {
  return hash3(u, v, index * 2 + view, seed);
}

cv::Rect screen_rect(const FrameContext& ctx, const Eigen::Vector3d& origin, const Instance& inst, cv::Size size) {
  // Project the bounding sphere conservatively: if its centre is near or behind the camera, use the image.
  const Eigen::Matrix3d R_cw = ctx.R_wc.transpose();
  const Eigen::Vector3d c = R_cw * (inst.t - origin);
  const double r = inst.obstacle->bound_radius_m;
  const cv::Rect full(0, 0, size.width, size.height);
  if (c.z() - r < 0.2) return full;
  const double zmin = c.z() - r;
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const double x = c.x() + sx * r, y = c.y() + sy * r;
      for (const double z : {zmin, c.z() + r}) {
        u0 = std::min(u0, ctx.cx + ctx.focal * x / z);
        u1 = std::max(u1, ctx.cx + ctx.focal * x / z);
        v0 = std::min(v0, ctx.cy + ctx.focal * y / z);
        v1 = std::max(v1, ctx.cy + ctx.focal * y / z);
      }
    }
  }
  const cv::Rect rect(static_cast<int>(std::floor(u0)) - 2, static_cast<int>(std::floor(v0)) - 2,
                      static_cast<int>(std::ceil(u1 - u0)) + 5, static_cast<int>(std::ceil(v1 - v0)) + 5);
  return rect & full;
}

FrameContext make_context(const MaritimeRenderer& r, const MaritimeScene& scene, int index) {
  FrameContext ctx;
  ctx.config = &r.config();
  ctx.scene = &scene;
  ctx.renderer = &r;
  ctx.time_s = index / r.config().camera.frame_rate_hz;
  ctx.focal = r.focal_px();
  ctx.cx = r.principal_point().x;
  ctx.cy = r.principal_point().y;
  ctx.R_wc = r.world_from_camera(index);
  for (const auto& o : scene.obstacles) {
    Instance inst;
    inst.obstacle = &o;
    r.obstacle_pose(o, index, inst.R, inst.t);
    inst.Rt = inst.R.transpose();
    ctx.instances.push_back(inst);
  }
  return ctx;
}

std::vector<cv::Point2d> sea_edge(FrameContext ctx) {
  const int W = ctx.config->camera.width_px, H = ctx.config->camera.height_px;
  const Eigen::Vector3d origin(0, 0, 0);
  for (auto& inst : ctx.instances) inst.screen = screen_rect(ctx, origin, inst, cv::Size(W, H));
  std::vector<cv::Point2d> edge;
  const int samples = 32;
  for (int k = 0; k <= samples; ++k) {
    const int u = static_cast<int>(std::lround(k * (W - 1.0) / samples));
    int row = H;
    for (int v = 0; v < H; ++v) {
      const Eigen::Vector3d d = (ctx.R_wc * Eigen::Vector3d((u - ctx.cx) / ctx.focal, (v - ctx.cy) / ctx.focal, 1.0)).normalized();
      double gx, gz, ratio = 1.0;
      if (trace(ctx, origin, d, u, v, false, gx, gz, ratio).label == kLabelWater) {
        row = v;
        break;
      }
    }
    edge.emplace_back(u, row);
  }
  return edge;
}

}  // namespace tidewatch::sim::maritime
