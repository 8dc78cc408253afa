#include "tidewatch/sim/maritime_drawing.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "tidewatch/sim/maritime_tracing.hpp"

namespace tidewatch::sim {
namespace maritime {

std::vector<Decal> make_decals(const MaritimeRenderer& r, int index, const std::vector<MaritimeObstacleTruth>& obstacles,
                               std::vector<cv::Rect2d>* boxes, std::vector<std::string>* kinds) {
  const auto& config = r.config();
  std::vector<Decal> decals;
  const double f = r.focal_px(), cx = r.principal_point().x, cy = r.principal_point().y;
  const double W = config.camera.width_px, H = config.camera.height_px, h = config.camera.height_m;
  const Eigen::Matrix3d R_wc = r.world_from_camera(index);
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const auto& dist = config.distractors;
  const double B = config.camera.baseline_m;
  // Depth (camera z) of the mean water plane seen through a left pixel.
  const auto water_z = [&](double u, double v) {
    const Eigen::Vector3d d = R_wc * Eigen::Vector3d((u - cx) / f, (v - cy) / f, 1.0);
    if (d.y() <= 1e-6) return kInf;
    return h / d.y();  // camera z = t * 1 since the camera-frame ray has z = 1
  };
  // Disparity k times the water's, k from base_disparity_factor at the bottom edge to disparity_factor
  // at the top (each jittered per decal): a slanted patch of false points rising from near the water.
  const auto set_disparity = [&](Decal& d) {
    const std::uint32_t hsh = mix32(d.seed ^ 0x2545f491U);
    const double j1 = 2.0 * unit(hsh) - 1.0, j2 = 2.0 * unit(mix32(hsh)) - 1.0;
    const double k_top = dist.disparity_factor * (1.0 + dist.factor_jitter * j1);
    const double k_bottom = std::min(k_top, dist.base_disparity_factor * (1.0 + dist.factor_jitter * j2));
    double z_top = water_z(d.cx, d.cy - d.ry);
    const double z_bottom = water_z(d.cx, d.cy + d.ry);
    if (!std::isfinite(z_bottom)) return false;
    if (!std::isfinite(z_top)) z_top = z_bottom;
    d.disparity_top_px = k_top * f * B / z_top;
    d.disparity_bottom_px = k_bottom * f * B / z_bottom;
    return true;
  };
  const cv::Rect2d full(-0.5, -0.5, W, H);
  const auto add = [&](const Decal& d, const char* kind) {
    const cv::Rect2d box = cv::Rect2d(d.cx - d.rx, d.cy - d.ry, 2 * d.rx, 2 * d.ry) & full;
    if (box.width <= 1 || box.height <= 1) return;
    decals.push_back(d);
    if (boxes != nullptr) boxes->push_back(box);
    if (kinds != nullptr) kinds->emplace_back(kind);
  };
  for (const auto& ob : obstacles) {
    const MaritimeObstacle* o = nullptr;
    for (const auto& cand : r.scene().obstacles) {
      if (cand.id == ob.id) o = &cand;
    }
    if (o == nullptr || !o->has_reflection) continue;
    const double bh = std::min(ob.box_px.height, 0.5 * ob.box_px.width + 10.0);
    Decal d;
    d.cx = ob.box_px.x + 0.5 * ob.box_px.width;
    d.ry = std::max(3.0, 0.35 * bh);
    d.cy = ob.box_px.y + ob.box_px.height + d.ry + 1.0;
    d.rx = std::max(4.0, 0.42 * ob.box_px.width);
    d.colour = o->parts.front().colour_bgr * 0.8;
    d.strength = 0.85;
    d.seed = static_cast<std::uint32_t>(o->id) * 0x51ed27U + static_cast<std::uint32_t>(index / 3);
    d.glint = false;
    if (!set_disparity(d)) continue;
    add(d, "reflection");
  }
  const int life = config.distractors.glint_lifetime_frames;
  for (const auto& g : r.scene().glints) {
    if (g.first_frame > index) break;
    if (g.last_frame < index || g.first_frame + life <= index - life) continue;
    const Eigen::Vector3d c = R_cw * Eigen::Vector3d(g.x_m, h, g.z_m);
    if (c.z() < 1.0) continue;
    Decal d;
    d.cx = cx + f * c.x() / c.z();
    d.cy = cy + f * c.y() / c.z();
    d.rx = std::max(4.0, 0.5 * f * g.size_m / c.z());
    d.ry = std::max(3.0, 0.5 * d.rx);
    d.colour = cv::Vec3d(1.0, 1.0, 1.0);
    d.strength = 0.95;
    d.seed = g.texture_seed;
    d.glint = true;
    if (!set_disparity(d)) continue;
    add(d, "glint");
  }
  return decals;
}

namespace {

/// Per obstacle of the left view: the pixels of its unoccluded silhouette, those where it is the nearest
/// surface, and their bounding box (u0, v0, u1, v1), inclusive.
struct Visibility {
  Visibility(std::size_t n, int width, int height)
      : silhouette(n, 0), visible(n, 0), box(n, cv::Vec4i(width, height, -1, -1)) {}
  void add(const Visibility& o) {
    for (std::size_t k = 0; k < silhouette.size(); ++k) {
      silhouette[k] += o.silhouette[k];
      visible[k] += o.visible[k];
      for (int c = 0; c < 2; ++c) box[k][c] = std::min(box[k][c], o.box[k][c]);
      for (int c = 2; c < 4; ++c) box[k][c] = std::max(box[k][c], o.box[k][c]);
    }
  }
  std::vector<long> silhouette, visible;
  std::vector<cv::Vec4i> box;
};

/// One view of one frame being drawn.
struct View {
  int index = 0;
  int view = 0;                      ///< 0 left, 1 right
  Eigen::Vector3d origin;            ///< the camera centre in W
  const std::vector<Decal>* decals = nullptr;
  std::uint32_t seed = 0;
  double noise_sigma = 0.0;
  cv::Mat image, labels, depth;      ///< depth: left view only
};

/// The colour of the surface a ray meets (gx, gz: the wave gradient at a water hit).
cv::Vec3d surface_colour(const FrameContext& ctx, const Hit& hit, const Eigen::Vector3d& origin, const Eigen::Vector3d& d,
                         double gx, double gz, std::uint32_t seed) {
  if (hit.label == kLabelSky) return sky_colour(d, seed ^ 0x13572468U);
  const Eigen::Vector3d p = origin + hit.t * d;
  if (hit.label == kLabelWater) return water_colour(ctx, p, gx, gz);
  if (hit.label == kLabelShore) return shore_colour(ctx, p, hit.t);
  return obstacle_colour(ctx, hit, p);
}

/// Blends the decals covering pixel (u, v) of a view into its colour (a water pixel); its label becomes
/// kLabelDistractor where one does.
void draw_decals(const std::vector<Decal>& decals, int view, int u, int v, cv::Vec3d& c, int& label) {
  for (const auto& dec : decals) {
    const double dv = v - dec.cy;
    const double shift = view == 1 ? dec.disparity_top_px + (dec.disparity_bottom_px - dec.disparity_top_px) *
                                                               (dv + dec.ry) / (2.0 * dec.ry)
                                   : 0.0;
    const double du = u + shift - dec.cx;
    if (std::abs(du) >= dec.rx || std::abs(dv) >= dec.ry) continue;
    const double m = 1.0 - (du * du) / (dec.rx * dec.rx) - (dv * dv) / (dec.ry * dec.ry);
    if (m <= 0) continue;
    double alpha;
    cv::Vec3d colour = dec.colour;
    if (dec.glint) {
      const double n = value_noise2(du / 1.7, dv / 1.7, dec.seed);
      alpha = dec.strength * smoothstep(0.0, 0.25, m) * smoothstep(0.3, 0.55, n);
    } else {
      const double n = 0.6 * value_noise2(du / 3.0, dv / 1.2, dec.seed) +
                       0.4 * value_noise2(du / 1.5, dv / 2.5, dec.seed + 1);
      alpha = dec.strength * smoothstep(0.0, 0.3, m);
      colour = dec.colour * (0.3 + 1.2 * n);
    }
    c = lerp(c, colour, alpha);
    label = kLabelDistractor;
  }
}

/// The left view's counts for the obstacle hit at (u, v) and those whose silhouette covers it (`marks`).
void count_visibility(const FrameContext& ctx, const Hit& hit, const std::vector<std::uint8_t>& marks, int u, int v,
                      Visibility& counts) {
  for (std::size_t k = 0; k < marks.size(); ++k) {
    counts.silhouette[k] += marks[k];
    if (hit.instance == &ctx.instances[k]) {
      ++counts.visible[k];
      cv::Vec4i& b = counts.box[k];
      b[0] = std::min(b[0], u);
      b[1] = std::min(b[1], v);
      b[2] = std::max(b[2], u);
      b[3] = std::max(b[3], v);
    }
  }
}

/// Draws rows [rows.start, rows.end) of a view: colour, label and (left view) depth and visibility.
void draw_rows(const FrameContext& ctx, View& view, const cv::Range& rows, Visibility& counts) {
  const int W = view.image.cols;
  std::vector<std::uint8_t> marks(ctx.instances.size(), 0);
  const bool left = view.view == 0;
  for (int v = rows.start; v < rows.end; ++v) {
    auto* px = view.image.ptr<cv::Vec3b>(v);
    auto* lab = view.labels.ptr<int>(v);
    float* dep = left ? view.depth.ptr<float>(v) : nullptr;
    double ratio = 1.0;  // Newton start for the water hit, carried along the row
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d dc((u - ctx.cx) / ctx.focal, (v - ctx.cy) / ctx.focal, 1.0);
      const Eigen::Vector3d d = (ctx.R_wc * dc).normalized();
      double gx = 0, gz = 0;
      if (left) std::fill(marks.begin(), marks.end(), std::uint8_t{0});
      const Hit hit = trace(ctx, view.origin, d, u, v, true, gx, gz, ratio, left ? marks.data() : nullptr);
      if (left) count_visibility(ctx, hit, marks, u, v, counts);
      cv::Vec3d c = surface_colour(ctx, hit, view.origin, d, gx, gz, view.seed);
      int label = hit.label;
      if (hit.label == kLabelWater) draw_decals(*view.decals, view.view, u, v, c, label);
      if (view.noise_sigma > 0) {
        const std::uint32_t hh = pixel_hash(view.seed, view.index, view.view, u, v);
        const double n = ((hh & 0xffff) / 65535.0 + (hh >> 16) / 65535.0 - 1.0) * std::sqrt(6.0) * view.noise_sigma / 255.0;
        c += cv::Vec3d(n, n, n);
      }
      px[u] = cv::Vec3b(cv::saturate_cast<uchar>(c[0] * 255.0), cv::saturate_cast<uchar>(c[1] * 255.0),
                        cv::saturate_cast<uchar>(c[2] * 255.0));
      lab[u] = label;
      if (dep != nullptr) {
        dep[u] = hit.label == kLabelSky ? std::numeric_limits<float>::infinity()
                                        : static_cast<float>(hit.t * (ctx.R_wc.transpose() * d).z());
      }
    }
  }
}

/// The left view's visibility written into the truth of its obstacles.
void set_visibility(const FrameContext& ctx, const Visibility& counts, MaritimeFrameTruth& truth) {
  for (auto& ot : truth.obstacles) {
    for (std::size_t k = 0; k < ctx.instances.size(); ++k) {
      if (ctx.instances[k].obstacle->id != ot.id) continue;
      ot.silhouette_px = counts.silhouette[k];
      ot.visible_fraction =
          counts.silhouette[k] > 0 ? static_cast<double>(counts.visible[k]) / counts.silhouette[k] : 0.0;
      const cv::Vec4i& b = counts.box[k];
      ot.visible_box_px = b[2] >= b[0] ? cv::Rect2d(b[0], b[1], b[2] - b[0] + 1, b[3] - b[1] + 1) : cv::Rect2d();
    }
  }
}

}  // namespace
}  // namespace maritime

MaritimeStereoFrame MaritimeRenderer::render(int index) const {
  using namespace maritime;
  if (index < 0) throw std::invalid_argument("MaritimeRenderer::render: frame index " + std::to_string(index) + " < 0");
  MaritimeStereoFrame out;
  out.truth = truth(index);
  out.imu = imu(index);
  const std::vector<Decal> decals = make_decals(*this, index, out.truth.obstacles, nullptr, nullptr);
  FrameContext ctx = make_context(*this, scene_, index);
  const int W = config_.camera.width_px, H = config_.camera.height_px;
  const cv::Size size(W, H);
  for (int v = 0; v < 2; ++v) {
    View view;
    view.index = index;
    view.view = v;
    view.origin = ctx.R_wc * Eigen::Vector3d(v == 0 ? 0.0 : config_.camera.baseline_m, 0, 0);
    view.decals = &decals;
    view.seed = static_cast<std::uint32_t>(config_.seed);
    view.noise_sigma = config_.camera.sensor_noise;
    for (auto& inst : ctx.instances) inst.screen = screen_rect(ctx, view.origin, inst, size);
    view.image.create(size, CV_8UC3);
    view.labels.create(size, CV_32S);
    if (v == 0) view.depth.create(size, CV_32F);
    Visibility counts(ctx.instances.size(), W, H);
    std::mutex count_mutex;
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      Visibility local(ctx.instances.size(), W, H);
      draw_rows(ctx, view, rows, local);
      const std::lock_guard<std::mutex> lock(count_mutex);
      counts.add(local);
    });
    if (v == 0) {
      set_visibility(ctx, counts, out.truth);
      out.left = view.image;
      out.left_labels = view.labels;
      out.left_depth_m = view.depth;
    } else {
      out.right = view.image;
      out.right_labels = view.labels;
    }
  }
  return out;
}

}  // namespace tidewatch::sim
