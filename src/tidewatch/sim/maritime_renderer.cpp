#include "tidewatch/sim/maritime_renderer.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>

#include "tidewatch/sim/maritime_drawing.hpp"
#include "tidewatch/sim/maritime_noise.hpp"
#include "tidewatch/sim/maritime_tracing.hpp"

namespace tidewatch::sim {

using maritime::kInf;
using maritime::kPi;
using maritime::fast_sincos;
using maritime::mix32;

// ---- renderer -------------------------------------------------------------------------------------------
MaritimeRenderer::MaritimeRenderer(const MaritimeSimConfig& config, int glint_horizon_frames)
    : MaritimeRenderer(config, make_maritime_scene(config, glint_horizon_frames)) {}

MaritimeRenderer::MaritimeRenderer(const MaritimeSimConfig& config, MaritimeScene scene)
    : config_(config), scene_(std::move(scene)) {
  config_.validate();
  focal_px_ = config_.focal_px();
  cx_ = 0.5 * (config_.camera.width_px - 1);
  cy_ = 0.5 * (config_.camera.height_px - 1);
}

io::StereoCalibration MaritimeRenderer::calibration() const {
  io::StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << focal_px_, 0, cx_, 0, focal_px_, cy_, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -config_.camera.baseline_m, 0, 0);
  c.image_size = cv::Size(config_.camera.width_px, config_.camera.height_px);
  return c;
}

Eigen::Vector3d MaritimeRenderer::attitude(int index) const {
  const double t = index / config_.camera.frame_rate_hz;
  const auto& m = config_.motion;
  const double d2r = kPi / 180.0;
  const double roll = m.roll_amplitude_deg * d2r *
                      (0.8 * std::sin(2 * kPi * t / m.roll_period_s + scene_.roll_phase) +
                       0.2 * std::sin(2 * kPi * t / (0.43 * m.roll_period_s) + scene_.roll_phase2));
  const double pitch = m.pitch_amplitude_deg * d2r *
                       (0.8 * std::sin(2 * kPi * t / m.pitch_period_s + scene_.pitch_phase) +
                        0.2 * std::sin(2 * kPi * t / (0.37 * m.pitch_period_s) + scene_.pitch_phase2));
  const double yaw = m.yaw_amplitude_deg * d2r * std::sin(2 * kPi * t / (5.0 * m.roll_period_s) + scene_.yaw_phase);
  return {roll, pitch, yaw};
}

Eigen::Matrix3d MaritimeRenderer::world_from_camera(int index) const {
  const Eigen::Vector3d a = attitude(index);
  io::ImuSample s{a.x(), a.y(), a.z(), true};
  const Eigen::Matrix3d P = io::default_camera_from_body();
  return P * io::world_from_body(s) * P.transpose();
}

io::ImuSample MaritimeRenderer::imu(int index) const {
  const Eigen::Vector3d a = attitude(index);
  std::mt19937 rng(mix32(static_cast<std::uint32_t>(config_.seed) * 0x9e3779b1U ^ mix32(static_cast<std::uint32_t>(index) + 0x1234567U)));
  std::normal_distribution<double> noise(0.0, config_.motion.imu_noise_deg * kPi / 180.0);
  io::ImuSample s;
  s.roll_rad = a.x() + noise(rng);
  s.pitch_rad = a.y() + noise(rng);
  s.yaw_rad = a.z() + noise(rng);
  s.has_yaw = true;
  return s;
}

double MaritimeRenderer::wave_height(double x, double z, double t) const {
  double h = 0.0;
  for (const auto& w : scene_.waves) {
    double sn, cs;
    fast_sincos(w.kx * x + w.kz * z - w.omega * t + w.phase, sn, cs);
    h += w.amplitude_m * sn;
  }
  return h / (1.0 + (x * x + z * z) / (80.0 * 80.0));  // the same range fade as the rendered surface
}

void MaritimeRenderer::obstacle_pose(const MaritimeObstacle& o, int index, Eigen::Matrix3d& R, Eigen::Vector3d& t) const {
  const double time = index / config_.camera.frame_rate_hz;
  R = rotation_about_y(o.heading_rad);
  t = o.position0_m + o.velocity_mps * time;
  if (o.bobs) t.y() -= 0.8 * wave_height(t.x(), t.z(), time);
}

namespace {

/// Points on the surface of an obstacle's part above the water level h (world y <= h), in W: a grid on
/// its spheres with their waterline circles, the corners of its convex parts cut at the water.
std::vector<Eigen::Vector3d> above_water_points(const MaritimeObstacle& o, const Eigen::Matrix3d& R,
                                                const Eigen::Vector3d& t, double h) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& part : o.parts) {
    if (part.type == MaritimePrimitive::Type::kSphere) {
      const int n_lat = 48, n_lon = 96;
      for (int i = 0; i <= n_lat; ++i) {
        const double th = kPi * i / n_lat;
        for (int j = 0; j < n_lon; ++j) {
          const double ph = 2 * kPi * j / n_lon;
          const Eigen::Vector3d local =
              part.centre + part.radius_m * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
          const Eigen::Vector3d w = R * local + t;
          if (w.y() <= h) pts.push_back(w);
        }
      }
      // The waterline circle (the silhouette's lower edge).
      const Eigen::Vector3d c_w = R * part.centre + t;
      const double dy = h - c_w.y();
      if (std::abs(dy) < part.radius_m) {
        const double rr = std::sqrt(part.radius_m * part.radius_m - dy * dy);
        for (int j = 0; j < 180; ++j) {
          const double ph = 2 * kPi * j / 180;
          pts.emplace_back(c_w.x() + rr * std::cos(ph), h, c_w.z() + rr * std::sin(ph));
        }
      }
    } else {
      // Above-water polytope: the part's planes plus y_world <= h expressed locally.
      std::vector<Eigen::Vector4d> planes = part.planes;
      const Eigen::Vector3d n_local = R.transpose() * Eigen::Vector3d::UnitY();  // world y in local
      planes.emplace_back(n_local.x(), n_local.y(), n_local.z(), t.y() - h);
      for (const auto& v : convex_vertices(planes)) pts.push_back(R * v + t);
    }
  }
  return pts;
}

/// The truth of one obstacle seen from the left camera (R_cw: camera from W); none when it is not above
/// the water or not in the image.
std::optional<MaritimeObstacleTruth> obstacle_truth(const MaritimeRenderer& r, const MaritimeObstacle& o, int index,
                                                    double time_s, const Eigen::Matrix3d& R_cw) {
  const MaritimeSimConfig& config = r.config();
  const double W = config.camera.width_px, H = config.camera.height_px;
  const double f = r.focal_px(), cx = r.principal_point().x, cy = r.principal_point().y;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  r.obstacle_pose(o, index, R, t);
  // The water level at the obstacle: the local wave height at its centre for floating obstacles.
  const double h = config.camera.height_m - (o.bobs ? r.wave_height(t.x(), t.z(), time_s) : 0.0);
  // Sample the surface of the part above the mean water level (world y <= h).
  const std::vector<Eigen::Vector3d> pts = above_water_points(o, R, t, h);
  if (pts.empty()) return std::nullopt;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf, nearest = kInf;
  bool any_front = false;
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    nearest = std::min(nearest, p.norm());
    const Eigen::Vector3d c = R_cw * p;
    if (c.z() < 0.05) continue;
    any_front = true;
    const double u = cx + f * c.x() / c.z(), v = cy + f * c.y() / c.z();
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  if (!any_front) return std::nullopt;
  // Pixel centres run from 0 to W-1; the visible image spans [-0.5, W-0.5].
  const cv::Rect2d full(-0.5, -0.5, W, H);
  const cv::Rect2d raw(u0, v0, u1 - u0, v1 - v0);
  const cv::Rect2d clipped = raw & full;
  if (clipped.width <= 0 || clipped.height <= 0) return std::nullopt;
  MaritimeObstacleTruth ot;
  ot.id = o.id;
  ot.kind = o.kind;
  ot.centre_m = R_cw * (0.5 * (lo + hi));
  ot.size_m = hi - lo;
  ot.box_px = clipped;
  ot.distance_m = ot.centre_m.norm();
  ot.nearest_m = nearest;
  ot.moving = o.moving;
  ot.truncated = clipped.width < raw.width - 1e-9 || clipped.height < raw.height - 1e-9;
  return ot;
}

}  // namespace

// ---- ground truth -------------------------------------------------------------------------------------
MaritimeFrameTruth MaritimeRenderer::truth(int index) const {
  MaritimeFrameTruth truth;
  truth.index = index;
  truth.time_s = index / config_.camera.frame_rate_hz;
  const Eigen::Vector3d a = attitude(index);
  truth.roll_rad = a.x();
  truth.pitch_rad = a.y();
  truth.yaw_rad = a.z();
  truth.camera_height_m = config_.camera.height_m;
  const Eigen::Matrix3d R_wc = world_from_camera(index);
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const Eigen::Vector3d down_c = R_cw * Eigen::Vector3d::UnitY();
  truth.water_normal = -down_c;
  truth.water_offset_m = config_.camera.height_m;
  for (const auto& o : scene_.obstacles) {
    if (auto ot = obstacle_truth(*this, o, index, truth.time_s, R_cw)) truth.obstacles.push_back(*ot);
  }
  maritime::make_decals(*this, index, truth.obstacles, &truth.distractor_boxes, &truth.distractor_kinds);
  truth.sea_edge = maritime::sea_edge(maritime::make_context(*this, scene_, index));
  return truth;
}

// ---- raw cameras ---------------------------------------------------------------------------------------
MaritimeRawCameras::MaritimeRawCameras(const MaritimeRenderer& renderer) {
  const auto& config = renderer.config();
  const io::StereoCalibration ideal = renderer.calibration();
  const double f = renderer.focal_px(), W = config.camera.width_px, H = config.camera.height_px;
  const double B = config.camera.baseline_m;
  const Eigen::Matrix3d G =
      Eigen::AngleAxisd(config.output.raw_rotation_deg * kPi / 180.0, Eigen::Vector3d(0.3, 1.0, 0.2).normalized())
          .toRotationMatrix();
  cv::Mat Gcv, GtCv;
  cv::eigen2cv(G, Gcv);
  cv::eigen2cv(Eigen::Matrix3d(G.transpose()), GtCv);
  io::StereoCalibration& c = calibration_;
  c.M1 = (cv::Mat_<double>(3, 3) << 1.08 * f, 0, 0.5 * (W - 1) + 0.01 * W, 0, 1.08 * f, 0.5 * (H - 1) - 0.008 * H, 0, 0, 1);
  c.M2 = (cv::Mat_<double>(3, 3) << 1.08 * f, 0, 0.5 * (W - 1) - 0.006 * W, 0, 1.08 * f, 0.5 * (H - 1) + 0.005 * H, 0, 0, 1);
  const double k1 = config.output.raw_distortion_k1;
  c.D1 = (cv::Mat_<double>(1, 5) << k1, -0.3 * k1, 0.0, 0.0, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << 0.9 * k1, -0.25 * k1, 0.0, 0.0, 0.0);
  c.R = Gcv * Gcv;
  c.T = -Gcv * (cv::Mat_<double>(3, 1) << B, 0.0, 0.0);
  c.image_size = ideal.image_size;
  c.R1 = Gcv.clone();
  c.R2 = GtCv.clone();
  c.P1 = cv::Mat::zeros(3, 4, CV_64F);
  ideal.M1.copyTo(c.P1(cv::Rect(0, 0, 3, 3)));
  c.P2 = c.P1.clone();
  c.P2.at<double>(0, 3) = -f * B;
  // For every raw pixel, where its ray lands in the rectified view: undistort, rotate by R_k, project.
  std::vector<cv::Point2f> raw;
  raw.reserve(static_cast<std::size_t>(W * H));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) raw.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  const auto build = [&](const cv::Mat& M, const cv::Mat& D, const cv::Mat& Rk, cv::Mat& mx, cv::Mat& my) {
    std::vector<cv::Point2f> rect;
    cv::undistortPoints(raw, rect, M, D, Rk, ideal.M1,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-6));
    mx.create(c.image_size, CV_32F);
    my.create(c.image_size, CV_32F);
    for (int v = 0; v < c.image_size.height; ++v) {
      for (int u = 0; u < c.image_size.width; ++u) {
        const auto& p = rect[static_cast<std::size_t>(v) * c.image_size.width + u];
        mx.at<float>(v, u) = p.x;
        my.at<float>(v, u) = p.y;
      }
    }
  };
  build(c.M1, c.D1, c.R1, map1x_, map1y_);
  build(c.M2, c.D2, c.R2, map2x_, map2y_);
}

void MaritimeRawCameras::distort(const cv::Mat& left_rectified, const cv::Mat& right_rectified, cv::Mat& left_raw,
                                 cv::Mat& right_raw) const {
  cv::remap(left_rectified, left_raw, map1x_, map1y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right_rectified, right_raw, map2x_, map2y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

}  // namespace tidewatch::sim
