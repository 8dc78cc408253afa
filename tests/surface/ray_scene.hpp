#pragma once
// Test-only scene: a camera above a water plane with box obstacles, ray cast per pixel to a point cloud
// that looks like a stereo cloud (one point per pixel, depth noise growing with Z^2), plus outliers.
// Also the ground-truth image box of every obstacle. Independent of the code under test (no
// tidewatch::surface functions are used here).
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

namespace tidewatch::surface::testing {

struct RayCamera {
  int width = 320, height = 240;
  double f = 250.0, cx = 160.0, cy = 120.0;
  Eigen::Matrix<double, 3, 4> p1() const {
    Eigen::Matrix<double, 3, 4> p;
    p << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0;
    return p;
  }
};

/// The 640x480 camera (f = 500 px) of the detector's ray-cast tests.
inline RayCamera vga_camera() {
  RayCamera cam;
  cam.width = 640;
  cam.height = 480;
  cam.f = 500;
  cam.cx = 319.5;
  cam.cy = 239.5;
  return cam;
}

/// An axis-aligned box in the world frame (x lateral/right, y forward, z up; the water is z = 0).
struct WorldBox {
  Eigen::Vector3d lo, hi;
};

/// A false stereo match on the water (paper 002 Fig. 2), as the maritime renderer's reflection decals
/// make it: the water seen through the pixels [u0, u1) x [v0, v1) is matched with a disparity linear in
/// the row, from k_top times the water's disparity at row v0 to k_bottom times the water's at row v1
/// (same column), and reconstructed at the depth of that disparity along the pixel's ray.
struct FalseMatchPatch {
  double u0, v0, u1, v1;
  double k_top = 2.5, k_bottom = 1.2;
};

struct RayScene {
  double camera_height_m = 0.7;
  std::vector<FalseMatchPatch> false_patches;
  double roll_rad = 0.0;   ///< positive: starboard down
  double pitch_rad = 0.0;  ///< positive: bow up
  std::vector<WorldBox> boxes;
  bool water_visible = true;

  /// World (x right, y forward, z up, origin on the water below the camera) -> camera (x right, y down,
  /// z forward): p_cam = R (p_world - c). The camera rotates with the boat: pitch about the lateral axis,
  /// roll about the forward axis.
  Eigen::Matrix3d world_to_camera() const {
    Eigen::Matrix3d level;  // level camera: cam x = world x, cam y = -world z, cam z = world y
    level << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    // Boat attitude in the world: pitch up = rotate about world x by +pitch (forward towards up);
    // roll starboard down = rotate about world y by +roll (x axis towards -z).
    const Eigen::Matrix3d r_pitch = Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d r_roll = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d body_in_world = r_pitch * r_roll;  // body axes expressed in the world
    return level * body_in_world.transpose();
  }
  Eigen::Vector3d camera_centre() const { return Eigen::Vector3d(0, 0, camera_height_m); }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& w) const { return world_to_camera() * (w - camera_centre()); }
  /// The water plane in the camera frame (n up, n.x + d = 0).
  Eigen::Vector4d camera_plane() const {
    const Eigen::Vector3d n = world_to_camera() * Eigen::Vector3d::UnitZ();
    Eigen::Vector4d p;
    p << n, camera_height_m;  // camera at height h: n.0 + d = h
    return p;
  }
};

/// Slab intersection of a ray with a box; the entry distance or nullopt.
inline std::optional<double> hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, const WorldBox& b) {
  double t0 = 0.0, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::nullopt;
      continue;
    }
    double ta = (b.lo[a] - o[a]) / dir[a], tb = (b.hi[a] - o[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

struct RayCloudOptions {
  int stride = 1;
  double max_range_m = 25.0;
  double depth_noise_px = 0.25;  ///< disparity noise; depth sigma = Z^2 sigma / (f b)
  double baseline_m = 0.2;
  double outlier_fraction = 0.02;  ///< extra random points in the frustum, share of the hits
  unsigned seed = 1;
};

struct RayCloud {
  std::vector<Eigen::Vector3f> points;        ///< camera frame
  std::vector<int> box_of_point;              ///< -1 water/outlier, -2 false match, else index of the box
};

inline RayCloud ray_cast(const RayScene& scene, const RayCamera& cam, const RayCloudOptions& o) {
  RayCloud out;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Matrix3d r_wc = scene.world_to_camera().transpose();  // camera -> world rotation
  const Eigen::Vector3d c = scene.camera_centre();
  for (int v = 0; v < cam.height; v += o.stride) {
    for (int u = 0; u < cam.width; u += o.stride) {
      const Eigen::Vector3d ray_cam((u - cam.cx) / cam.f, (v - cam.cy) / cam.f, 1.0);
      const Eigen::Vector3d dir = r_wc * ray_cam;  // t = camera depth along this (unnormalised) ray
      double best = 1e30;
      int which = -1;
      for (std::size_t b = 0; b < scene.boxes.size(); ++b) {
        const auto t = hit_box(c, dir, scene.boxes[b]);
        if (t && *t < best && *t > 1e-6) {
          best = *t;
          which = static_cast<int>(b);
        }
      }
      if (scene.water_visible && dir.z() < 0) {
        const double t = -c.z() / dir.z();
        if (t < best) {
          best = t;
          which = -1;
        }
      }
      if (best > 1e29) continue;
      double z = best;  // camera depth (ray_cam has unit z)
      if (which == -1) {
        // Camera depth of the water at pixel (u, row); disparity is proportional to 1 / depth.
        const auto water_depth = [&](double row) {
          const double dz = (r_wc * Eigen::Vector3d((u - cam.cx) / cam.f, (row - cam.cy) / cam.f, 1.0)).z();
          return dz < 0 ? -c.z() / dz : 1e30;
        };
        for (const auto& p : scene.false_patches) {
          if (u < p.u0 || u >= p.u1 || v < p.v0 || v >= p.v1) continue;
          const double a = (v - p.v0) / std::max(1e-9, p.v1 - p.v0);
          const double inverse = (1 - a) * p.k_top / water_depth(p.v0) + a * p.k_bottom / water_depth(p.v1);
          if (inverse > 0) z = 1.0 / inverse;
          which = -2;
          break;
        }
      }
      if (ray_cam.norm() * z > o.max_range_m) continue;
      const double sigma = z * z * o.depth_noise_px / (cam.f * o.baseline_m);
      const double zn = std::max(0.05, z + sigma * gauss(rng));
      out.points.push_back((ray_cam * zn).cast<float>());
      out.box_of_point.push_back(which);
    }
  }
  const std::size_t n_out = static_cast<std::size_t>(o.outlier_fraction * static_cast<double>(out.points.size()));
  std::uniform_real_distribution<double> uu(0, cam.width), vv(0, cam.height), zz(1.0, o.max_range_m);
  for (std::size_t i = 0; i < n_out; ++i) {
    const double z = zz(rng);
    out.points.emplace_back(static_cast<float>((uu(rng) - cam.cx) / cam.f * z),
                            static_cast<float>((vv(rng) - cam.cy) / cam.f * z), static_cast<float>(z));
    out.box_of_point.push_back(-1);
  }
  return out;
}

struct Rect {
  double x0, y0, x1, y1;
  double area() const { return std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0); }
};

inline double iou(const Rect& a, const Rect& b) {
  const Rect i{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
  const double inter = (i.x1 > i.x0 && i.y1 > i.y0) ? i.area() : 0.0;
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

/// Ground-truth image box of a world box: pinhole projection of its 8 corners, clipped to the image.
inline Rect ground_truth_box(const RayScene& scene, const RayCamera& cam, const WorldBox& b) {
  Rect r{1e30, 1e30, -1e30, -1e30};
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d w((i & 1) ? b.hi.x() : b.lo.x(), (i & 2) ? b.hi.y() : b.lo.y(),
                            (i & 4) ? b.hi.z() : std::max(0.0, b.lo.z()));
    const Eigen::Vector3d p = scene.to_camera(w);
    const double u = cam.f * p.x() / p.z() + cam.cx, v = cam.f * p.y() / p.z() + cam.cy;
    r.x0 = std::min(r.x0, u);
    r.y0 = std::min(r.y0, v);
    r.x1 = std::max(r.x1, u);
    r.y1 = std::max(r.y1, v);
  }
  r.x0 = std::clamp(r.x0, 0.0, double(cam.width));
  r.x1 = std::clamp(r.x1, 0.0, double(cam.width));
  r.y0 = std::clamp(r.y0, 0.0, double(cam.height));
  r.y1 = std::clamp(r.y1, 0.0, double(cam.height));
  return r;
}

/// The maritime renderer's reflection decal under box `b` of the scene: 0.7 min(height, width / 2 + 10)
/// pixels tall, starting just under the box's image box, matched at 2.5 times the water's disparity at
/// its top falling to 1.2 times at its bottom.
inline FalseMatchPatch reflection_patch(const RayScene& scene, const RayCamera& cam, std::size_t b) {
  const Rect r = ground_truth_box(scene, cam, scene.boxes[b]);
  const double rows = 0.7 * std::min(r.y1 - r.y0, 0.5 * (r.x1 - r.x0) + 10.0);
  return {r.x0, r.y1 + 1.0, r.x1, r.y1 + 1.0 + rows, 2.5, 1.2};
}

/// Greedy one-to-one matching by IoU (highest first); returns the number of matches with IoU >= min_iou.
inline int match_boxes(const std::vector<Rect>& truth, const std::vector<Rect>& detections, double min_iou) {
  struct Pair {
    double iou;
    std::size_t t, d;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.size(); ++t)
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const double v = iou(truth[t], detections[d]);
      if (v >= min_iou) pairs.push_back({v, t, d});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<bool> used_t(truth.size()), used_d(detections.size());
  int matches = 0;
  for (const auto& p : pairs) {
    if (used_t[p.t] || used_d[p.d]) continue;
    used_t[p.t] = used_d[p.d] = true;
    ++matches;
  }
  return matches;
}

}  // namespace tidewatch::surface::testing
