#pragma once
// Ray tracing of the maritime scene (internal to src/tidewatch/sim): the surfaces a ray meets (waves by
// Newton steps on the wave field, the shore, the obstacles' spheres and convex solids) and their colours.
// A FrameContext holds one frame's obstacle poses and camera rotation.
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "tidewatch/sim/maritime_noise.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"

namespace tidewatch::sim::maritime {

struct Instance {
  const MaritimeObstacle* obstacle = nullptr;
  Eigen::Matrix3d R;   // local -> world
  Eigen::Matrix3d Rt;  // world -> local
  Eigen::Vector3d t;
  cv::Rect screen;     // conservative pixel rectangle in this view (empty: none)
};

struct Hit {
  double t = kInf;
  int label = kLabelSky;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  const Instance* instance = nullptr;
  const MaritimePrimitive* part = nullptr;
};

/// Everything needed to shade one view of one frame.
struct FrameContext {
  const MaritimeSimConfig* config = nullptr;
  const MaritimeScene* scene = nullptr;
  const MaritimeRenderer* renderer = nullptr;
  double time_s = 0;
  double focal = 0, cx = 0, cy = 0;
  Eigen::Matrix3d R_wc;
  std::vector<Instance> instances;
};


/// The frame's context: the camera rotation and every obstacle's pose (screen rectangles not set).
FrameContext make_context(const MaritimeRenderer& r, const MaritimeScene& scene, int index);
/// A conservative pixel rectangle of an obstacle's bounding sphere seen from `origin` (the whole image
/// when the sphere reaches near or behind the camera).
cv::Rect screen_rect(const FrameContext& ctx, const Eigen::Vector3d& origin, const Instance& inst, cv::Size size);
/// Nearest surface along the ray. With `silhouettes`, instance k's entry is set to 1 when the ray hits
/// that obstacle in front of the water and shore, whether or not another obstacle is nearer (the
/// obstacle's unoccluded silhouette, for MaritimeObstacleTruth::visible_fraction). `gx`, `gz`: the wave
/// gradient at a water hit; `ratio`: the Newton start, carried from pixel to pixel along a row.
Hit trace(const FrameContext& ctx, const Eigen::Vector3d& o, const Eigen::Vector3d& d, int u, int v, bool obstacles,
          double& gx, double& gz, double& ratio, std::uint8_t* silhouettes = nullptr);
/// Per sampled column of the left view, the first row (top down) whose background ray (sea, shore,
/// pier; no other obstacles) reaches the sea; the image height when none does.
std::vector<cv::Point2d> sea_edge(FrameContext ctx);

cv::Vec3d sky_colour(const Eigen::Vector3d& d, std::uint32_t seed);
cv::Vec3d water_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double gx, double gz);
cv::Vec3d shore_colour(const FrameContext& ctx, const Eigen::Vector3d& p, double t);
cv::Vec3d obstacle_colour(const FrameContext& ctx, const Hit& hit, const Eigen::Vector3d& p);
/// The per-pixel image-noise hash of a view of a frame.
std::uint32_t pixel_hash(std::uint32_t seed, int index, int view, int u, int v);

}  // namespace tidewatch::sim::maritime
