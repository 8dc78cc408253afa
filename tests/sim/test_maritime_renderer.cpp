// The synthetic maritime stereo renderer: determinism, pinhole geometry and disparity, ground-truth
// boxes, attitude convention, water texture good enough for block matching, and distractors whose
// disparity is not the water's.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tidewatch/io/imu.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"

namespace tidewatch::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// No motion, waves, noise, shore, obstacles or distractors: a flat, textured sea under a sky.
MaritimeSimConfig quiet_config(int width, int height) {
  MaritimeSimConfig c;
  c.camera.width_px = width;
  c.camera.height_px = height;
  c.camera.sensor_noise = 0.0;
  c.motion.roll_amplitude_deg = c.motion.pitch_amplitude_deg = c.motion.yaw_amplitude_deg = 0.0;
  c.motion.imu_noise_deg = 0.0;
  c.sea.wave_amplitude_m = 0.0;
  c.sea.shore = false;
  c.obstacles.buoys = c.obstacles.boats = c.obstacles.swimmers = 0;
  c.distractors.reflections = false;
  c.distractors.glint_rate = 0.0;
  return c;
}

/// Axis-aligned box in object coordinates, written here independently of the renderer's helpers.
MaritimePrimitive test_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  MaritimePrimitive p;
  p.type = MaritimePrimitive::Type::kConvex;
  p.planes = {{1, 0, 0, -hi.x()}, {-1, 0, 0, lo.x()}, {0, 1, 0, -hi.y()},
              {0, -1, 0, lo.y()}, {0, 0, 1, -hi.z()}, {0, 0, -1, lo.z()}};
  for (int i = 0; i < 8; ++i) {
    p.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  p.colour_bgr = {0.2, 0.3, 0.8};
  return p;
}

MaritimeObstacle obstacle(int id, const std::string& kind, MaritimePrimitive part, const Eigen::Vector3d& position) {
  MaritimeObstacle o;
  o.id = id;
  o.kind = kind;
  o.parts.push_back(std::move(part));
  o.position0_m = position;
  o.bobs = false;
  o.bound_radius_m = 3.0;
  return o;
}

cv::Rect label_bounds(const cv::Mat& labels, int id, int* count = nullptr) {
  int u0 = labels.cols, u1 = -1, v0 = labels.rows, v1 = -1, n = 0;
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) {
      if (labels.at<int>(v, u) != id) continue;
      ++n;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
  }
  if (count != nullptr) *count = n;
  return n == 0 ? cv::Rect() : cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
}

TEST(MaritimeRenderer, DeterministicBySeed) {
  MaritimeSimConfig c = MaritimeSimConfig::scenario("reflections");
  c.camera.width_px = 160;
  c.camera.height_px = 120;
  c.seed = 5;
  const MaritimeRenderer a(c, 50), b(c, 50);
  const MaritimeStereoFrame fa = a.render(3), fb = b.render(3);
  EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.right, fb.right, cv::NORM_INF), 0.0);
  EXPECT_EQ(truth_to_json(fa.truth), truth_to_json(fb.truth));
  EXPECT_EQ(fa.imu.roll_rad, fb.imu.roll_rad);
  c.seed = 6;
  const MaritimeStereoFrame fc = MaritimeRenderer(c, 50).render(3);
  EXPECT_GT(cv::norm(fa.left, fc.left, cv::NORM_L1) / fa.left.total(), 1.0);
  EXPECT_NE(truth_to_json(fa.truth), truth_to_json(fc.truth));
}

// A fronto-parallel box face at Z = 8 m: its edges must land where an independent pinhole computation
// puts them, in both views, so the disparity is f B / Z; the depth map and the ground truth agree.
TEST(MaritimeRenderer, BoxFaceProjectsWithPinholeDisparity) {
  const MaritimeSimConfig c = quiet_config(320, 240);
  MaritimeScene scene = make_maritime_scene(c, 0);
  const double h = c.camera.height_m, Z = 8.0, B = c.camera.baseline_m;
  scene.obstacles.push_back(obstacle(1, "boat", test_box({-0.5, -1.0, 0.0}, {0.5, 0.0, 1.0}), {0.0, h, Z}));
  const MaritimeRenderer r(c, scene);
  const double f = c.focal_px(), cx = 0.5 * (320 - 1), cy = 0.5 * (240 - 1);
  EXPECT_NEAR(r.focal_px(), 3.5 / 3.75e-3 * 320 / 1278.0, 1e-9);
  const MaritimeStereoFrame fr = r.render(0);
  // Rows through the middle of the face (world y in [h - 0.9, h - 0.1]).
  const int v_lo = static_cast<int>(std::ceil(cy + f * (h - 0.9 - 0.0) / Z));
  const int v_hi = static_cast<int>(std::floor(cy + f * (h - 0.1) / Z));
  ASSERT_GT(v_hi - v_lo, 5);
  for (int v = v_lo; v <= v_hi; ++v) {
    for (int view = 0; view < 2; ++view) {
      const cv::Mat& labels = view == 0 ? fr.left_labels : fr.right_labels;
      const double shift = view == 0 ? 0.0 : B;
      int first = -1, last = -1;
      for (int u = 0; u < labels.cols; ++u) {
        if (labels.at<int>(v, u) == 1) {
          if (first < 0) first = u;
          last = u;
        }
      }
      ASSERT_GE(first, 0) << "row " << v << " view " << view;
      EXPECT_NEAR(first, std::ceil(cx + f * (-0.5 - shift) / Z), 1.0) << "row " << v << " view " << view;
      EXPECT_NEAR(last, std::floor(cx + f * (0.5 - shift) / Z), 1.0) << "row " << v << " view " << view;
    }
    int first_l = -1, first_r = -1;
    for (int u = 0; u < 320 && (first_l < 0 || first_r < 0); ++u) {
      if (first_l < 0 && fr.left_labels.at<int>(v, u) == 1) first_l = u;
      if (first_r < 0 && fr.right_labels.at<int>(v, u) == 1) first_r = u;
    }
    EXPECT_NEAR(first_l - first_r, f * B / Z, 1.0);
    EXPECT_NEAR(fr.left_depth_m.at<float>(v, 160), Z, 1e-3);
  }
  ASSERT_EQ(fr.truth.obstacles.size(), 1u);
  const auto& t = fr.truth.obstacles[0];
  // Independent: the front face's corners bound the projection (the back face projects inside it).
  EXPECT_NEAR(t.box_px.x, cx - 0.5 * f / Z, 1e-6);
  EXPECT_NEAR(t.box_px.y, cy + (h - 1.0) * f / Z, 1e-6);
  EXPECT_NEAR(t.box_px.width, f / Z, 1e-6);
  EXPECT_NEAR(t.box_px.height, f / Z, 1e-6);
  EXPECT_LE((t.centre_m - Eigen::Vector3d(0.0, h - 0.5, Z + 0.5)).norm(), 1e-9);
  EXPECT_LE((t.size_m - Eigen::Vector3d(1.0, 1.0, 1.0)).norm(), 1e-9);
  EXPECT_NEAR(t.distance_m, t.centre_m.norm(), 1e-12);
  EXPECT_FALSE(t.truncated);
}

// A floating sphere seen from a rolled and pitched rig: the ground-truth box equals the analytic
// bounding box of the sphere's projected outline (tangent planes through the camera centre) and
// contains every rendered pixel of it.
TEST(MaritimeRenderer, SphereBoxMatchesAnalyticOutline) {
  MaritimeSimConfig c = quiet_config(320, 240);
  c.motion.roll_amplitude_deg = 4.0;
  c.motion.pitch_amplitude_deg = 3.0;
  c.motion.yaw_amplitude_deg = 2.0;
  for (const Eigen::Vector3d& position : {Eigen::Vector3d(1.2, 0.7, 6.0), Eigen::Vector3d(-2.5, 0.7, 14.0)}) {
    MaritimeScene scene = make_maritime_scene(c, 0);
    MaritimePrimitive sphere;
    sphere.type = MaritimePrimitive::Type::kSphere;
    sphere.centre = {0.0, -0.5, 0.0};
    sphere.radius_m = 0.3;
    sphere.colour_bgr = {0.1, 0.1, 0.8};
    scene.obstacles.push_back(obstacle(1, "buoy", sphere, position));
    const MaritimeRenderer r(c, scene);
    const double f = r.focal_px(), cx = r.principal_point().x, cy = r.principal_point().y;
    for (const int index : {0, 9}) {
      const MaritimeStereoFrame fr = r.render(index);
      ASSERT_EQ(fr.truth.obstacles.size(), 1u);
      const cv::Rect2d box = fr.truth.obstacles[0].box_px;
      const Eigen::Vector3d C = r.world_from_camera(index).transpose() * (position + sphere.centre);
      const auto extremes = [&](double a) {  // roots of (b^2 - r^2) s^2 - 2 a b s + a^2 - r^2 = 0, b = C.z
        const double b = C.z(), rr = sphere.radius_m;
        const double disc = std::sqrt(a * a + b * b - rr * rr);
        return std::pair<double, double>{(a * b - rr * disc) / (b * b - rr * rr), (a * b + rr * disc) / (b * b - rr * rr)};
      };
      const auto [xs0, xs1] = extremes(C.x());
      const auto [ys0, ys1] = extremes(C.y());
      EXPECT_NEAR(box.x, cx + f * xs0, 0.05);
      EXPECT_NEAR(box.x + box.width, cx + f * xs1, 0.05);
      EXPECT_NEAR(box.y, cy + f * ys0, 0.05);
      EXPECT_NEAR(box.y + box.height, cy + f * ys1, 0.05);
      int n = 0;
      const cv::Rect px = label_bounds(fr.left_labels, 1, &n);
      ASSERT_GT(n, 20);
      EXPECT_GE(px.x, box.x - 0.5);
      EXPECT_LE(px.x + px.width - 1, box.x + box.width + 0.5);
      EXPECT_GE(px.y, box.y - 0.5);
      EXPECT_LE(px.y + px.height - 1, box.y + box.height + 0.5);
      // The outline is tight too: pixels reach within a pixel of every side.
      EXPECT_LE(px.x - box.x, 1.0);
      EXPECT_LE(box.y + box.height - (px.y + px.height - 1), 1.0);
    }
  }
}

// Every obstacle kind, moving, with boat motion: the rendered silhouette stays inside its box.
TEST(MaritimeRenderer, TruthBoxesContainSilhouettes) {
  for (const std::string scenario : {"open", "pier", "ship"}) {
    MaritimeSimConfig c = MaritimeSimConfig::scenario(scenario);
    c.camera.width_px = 256;
    c.camera.height_px = 192;
    c.sea.wave_amplitude_m = 0.0;  // the box is for the part above the (here flat) water
    c.obstacles.buoys = 4;
    c.obstacles.swimmers = 2;
    c.obstacles.moving_share = 1.0;
    c.seed = 11;
    const MaritimeRenderer r(c, 0);
    int checked = 0;
    for (const int index : {0, 12, 25}) {
      const MaritimeStereoFrame fr = r.render(index);
      for (const auto& o : fr.truth.obstacles) {
        int n = 0;
        const cv::Rect px = label_bounds(fr.left_labels, o.id, &n);
        if (n == 0) continue;  // hidden behind another obstacle
        ++checked;
        SCOPED_TRACE(scenario + " frame " + std::to_string(index) + " " + o.kind + " " + std::to_string(o.id));
        EXPECT_GE(px.x, o.box_px.x - 0.5);
        EXPECT_LE(px.x + px.width - 1, o.box_px.x + o.box_px.width + 0.5);
        EXPECT_GE(px.y, o.box_px.y - 0.5);
        EXPECT_LE(px.y + px.height - 1, o.box_px.y + o.box_px.height + 0.5);
        EXPECT_GT(o.distance_m, 0.5);
      }
      // Pixels labelled with an id always belong to an obstacle that has a box.
      for (int id = 1; id <= static_cast<int>(r.scene().obstacles.size()); ++id) {
        int n = 0;
        label_bounds(fr.left_labels, id, &n);
        const bool boxed = std::any_of(fr.truth.obstacles.begin(), fr.truth.obstacles.end(),
                                       [&](const MaritimeObstacleTruth& o) { return o.id == id; });
        EXPECT_TRUE(n == 0 || boxed) << "id " << id;
      }
    }
    EXPECT_GT(checked, 5) << scenario;
    if (scenario != "open") {
      const std::string big = scenario;
      const auto truth = r.truth(0);
      const auto it = std::find_if(truth.obstacles.begin(), truth.obstacles.end(),
                                   [&](const MaritimeObstacleTruth& o) { return o.kind == big; });
      ASSERT_NE(it, truth.obstacles.end());
      EXPECT_TRUE(it->truncated) << big << " is meant to be larger than the field of view";
    }
  }
}

// Attitude convention end to end: the water plane in the ground truth is the IMU-convention plane, the
// depth map of the flat sea lies on it, and bow-up pitch moves the horizon down in the image.
TEST(MaritimeRenderer, AttitudeConventionAndWaterPlane) {
  MaritimeSimConfig c = quiet_config(160, 120);
  c.motion.roll_amplitude_deg = 3.0;
  c.motion.pitch_amplitude_deg = 5.0;
  MaritimeScene scene = make_maritime_scene(c, 0);
  scene.roll_phase = scene.roll_phase2 = 0.0;                // roll 0 at t = 0
  scene.pitch_phase = scene.pitch_phase2 = kPi / 2;          // pitch +5 deg at t = 0
  const MaritimeRenderer r(c, scene);
  const MaritimeStereoFrame fr = r.render(0);
  EXPECT_NEAR(fr.truth.pitch_rad, 5.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(fr.truth.roll_rad, 0.0, 1e-12);
  // Horizon: first water row in the centre column, below the principal point for bow up.
  int horizon = -1;
  for (int v = 0; v < 120 && horizon < 0; ++v) {
    if (fr.left_labels.at<int>(v, 80) == kLabelWater) horizon = v;
  }
  const double f = r.focal_px(), cy = r.principal_point().y;
  EXPECT_NEAR(horizon, cy + f * std::tan(5.0 * kPi / 180.0), 1.5);
  for (const int index : {0, 7, 13}) {
    const MaritimeStereoFrame g = r.render(index);
    const io::ImuSample att{g.truth.roll_rad, g.truth.pitch_rad, g.truth.yaw_rad, true};
    const Eigen::Vector3d down = io::down_in_camera(att);
    EXPECT_LE((g.truth.water_normal + down).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(g.truth.water_offset_m, c.camera.height_m);
    int checked = 0;
    for (int v = 0; v < 120; v += 7) {
      for (int u = 0; u < 160; u += 11) {
        if (g.left_labels.at<int>(v, u) != kLabelWater) continue;
        const Eigen::Vector3d ray((u - r.principal_point().x) / f, (v - cy) / f, 1.0);
        const double z = c.camera.height_m / down.dot(ray);  // plane n.X + d = 0 along the ray
        EXPECT_NEAR(g.left_depth_m.at<float>(v, u), z, 1e-4 * z + 1e-4);
        ++checked;
      }
    }
    EXPECT_GT(checked, 40);
  }
}

TEST(MaritimeRenderer, ImuIsTruthPlusNoise) {
  MaritimeSimConfig c;
  c.motion.imu_noise_deg = 0.5;
  const MaritimeRenderer r(c, 0);
  double sum = 0, sum2 = 0;
  const int n = 400;
  double max_roll = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d a = r.attitude(i);
    const io::ImuSample s = r.imu(i);
    const double e = (s.pitch_rad - a.y()) * 180.0 / kPi;
    sum += e;
    sum2 += e * e;
    max_roll = std::max(max_roll, std::abs(a.x()) * 180.0 / kPi);
    EXPECT_TRUE(s.has_yaw);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sd, 0.5, 0.08);
  EXPECT_GT(max_roll, 1.5);  // the boat does roll (amplitude 3 deg)
  EXPECT_LE(max_roll, 3.0 + 1e-9);
  // Smooth: frame-to-frame change well below the amplitude.
  // Smooth: the largest roll rate is A (0.8 * 2 pi / T + 0.2 * 2 pi / (0.43 T)) = 6 deg/s, 0.6 deg per frame.
  for (int i = 1; i < 50; ++i) EXPECT_LT(std::abs(r.attitude(i).x() - r.attitude(i - 1).x()), 0.65 * kPi / 180.0);
}

// The sea texture is attached to the surface: StereoBM (the paper's matcher) finds the water and
// its depth is the plane's.
TEST(MaritimeRenderer, WaterTextureSupportsBlockMatching) {
  MaritimeSimConfig c = quiet_config(640, 480);
  c.sea.wave_amplitude_m = 0.03;
  c.camera.sensor_noise = 1.5;
  const MaritimeRenderer r(c, 0);
  const MaritimeStereoFrame fr = r.render(2);
  cv::Mat gl, gr, disp;
  cv::cvtColor(fr.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(fr.right, gr, cv::COLOR_BGR2GRAY);
  auto bm = cv::StereoBM::create(64, 15);
  bm->compute(gl, gr, disp);
  const double f = r.focal_px(), cy = r.principal_point().y, h = c.camera.height_m, B = c.camera.baseline_m;
  std::vector<double> errors;
  int valid = 0, total = 0, textured = 0, windows = 0;
  for (int v = 0; v < 480; v += 3) {
    const double z_plane = v > cy ? f * h / (v - cy) : 1e9;
    if (z_plane < 2.5 || z_plane > 20.0 || v > 480 - 8) continue;
    for (int u = 72; u < 640 - 8; u += 3) {
      ++total;
      const short d = disp.at<short>(v, u);
      if (d > 0) {
        ++valid;
        const double z = f * B / (d / 16.0);
        errors.push_back(std::abs(z - z_plane) / z_plane);
      }
      if (u % 15 == 0 && v >= 7) {
        cv::Scalar mean, sd;
        cv::meanStdDev(gl(cv::Rect(u - 7, v - 7, 15, 15)), mean, sd);
        ++windows;
        if (sd[0] > 4.0) ++textured;
      }
    }
  }
  ASSERT_GT(total, 1000);
  EXPECT_GT(static_cast<double>(textured) / windows, 0.95) << "local contrast on the water";
  EXPECT_GT(static_cast<double>(valid) / total, 0.7) << "valid StereoBM share on the water";
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05) << "median relative depth error";
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.2) << "90th percentile relative depth error";
}

// Reflections and glints are drawn with disparity_factor x the water's disparity: the right view's
// decal is shifted by that much, and StereoBM puts the points above the water.
/// A renderer of a flat, quiet sea with a single glint 7 m ahead.
std::unique_ptr<MaritimeRenderer> one_glint_renderer(double top_factor, double base_factor) {
  MaritimeSimConfig c = quiet_config(640, 480);
  c.distractors.disparity_factor = top_factor;
  c.distractors.base_disparity_factor = base_factor;
  c.distractors.factor_jitter = 0.0;
  MaritimeScene scene = make_maritime_scene(c, 0);
  MaritimeGlint g;
  g.first_frame = 0;
  g.last_frame = 5;
  g.x_m = -1.0;
  g.z_m = 7.0;
  g.size_m = 0.8;
  g.texture_seed = 99;
  scene.glints.push_back(g);
  return std::make_unique<MaritimeRenderer>(c, scene);
}

/// Heights above the water of the StereoBM points on the distractor pixels of the left view.
std::vector<double> distractor_heights(const MaritimeRenderer& r, const MaritimeStereoFrame& fr) {
  const double f = r.focal_px(), cy = r.principal_point().y;
  const double h = r.config().camera.height_m, B = r.config().camera.baseline_m;
  cv::Mat gl, gr, disp;
  cv::cvtColor(fr.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(fr.right, gr, cv::COLOR_BGR2GRAY);
  cv::StereoBM::create(96, 11)->compute(gl, gr, disp);
  std::vector<double> heights;
  for (int v = 0; v < disp.rows; ++v) {
    for (int u = 0; u < disp.cols; ++u) {
      if (fr.left_labels.at<int>(v, u) != kLabelDistractor) continue;
      const short d = disp.at<short>(v, u);
      if (d <= 0) continue;
      const double z = f * B / (d / 16.0);
      heights.push_back(h - (v - cy) * z / f);
    }
  }
  std::sort(heights.begin(), heights.end());
  return heights;
}

// With a bottom factor near 1 the false points form a slanted patch rising from near the water.
TEST(MaritimeRenderer, DistractorPatchRisesFromTheWater) {
  const auto r = one_glint_renderer(2.5, 1.1);
  const MaritimeStereoFrame fr = r->render(1);
  const std::vector<double> heights = distractor_heights(*r, fr);
  ASSERT_GT(heights.size(), 20u);
  EXPECT_LT(heights[heights.size() / 10], 0.25) << "low end of the patch";
  EXPECT_GT(heights[heights.size() * 9 / 10], 0.3) << "high end of the patch";
}

TEST(MaritimeRenderer, DistractorsHaveWrongDisparity) {
  MaritimeSimConfig c = quiet_config(640, 480);
  c.distractors.disparity_factor = 2.5;
  c.distractors.base_disparity_factor = 2.5;
  c.distractors.factor_jitter = 0.0;
  MaritimeScene scene = make_maritime_scene(c, 0);
  MaritimeGlint g;
  g.first_frame = 0;
  g.last_frame = 5;
  g.x_m = -1.0;
  g.z_m = 7.0;
  g.size_m = 0.8;
  g.texture_seed = 99;
  scene.glints.push_back(g);
  const MaritimeRenderer r(c, scene);
  const MaritimeStereoFrame fr = r.render(1);
  ASSERT_EQ(fr.truth.distractor_boxes.size(), 1u);
  EXPECT_EQ(fr.truth.distractor_kinds[0], "glint");
  const double f = r.focal_px(), cx = r.principal_point().x, cy = r.principal_point().y;
  const double h = c.camera.height_m, B = c.camera.baseline_m;
  const double expected_d = 2.5 * f * B / 7.0;
  const cv::Rect2d box = fr.truth.distractor_boxes[0];
  EXPECT_NEAR(box.x + 0.5 * box.width, cx + f * (-1.0) / 7.0, 0.5);
  EXPECT_NEAR(box.y + 0.5 * box.height, cy + f * h / 7.0, 0.5);
  const auto centroid = [](const cv::Mat& labels) {
    double su = 0;
    int n = 0;
    for (int v = 0; v < labels.rows; ++v) {
      for (int u = 0; u < labels.cols; ++u) {
        if (labels.at<int>(v, u) == kLabelDistractor) {
          su += u;
          ++n;
        }
      }
    }
    return n > 0 ? su / n : -1.0;
  };
  EXPECT_NEAR(centroid(fr.left_labels) - centroid(fr.right_labels), expected_d, 0.5);
  // StereoBM on the glint: where it locks on the specks (not the water between them), a disparity
  // k times the water's, i.e. points at h (1 - 1/k) = 0.42 m.
  const std::vector<double> heights = distractor_heights(r, fr);
  ASSERT_GT(heights.size(), 20u);
  const auto above = std::count_if(heights.begin(), heights.end(), [](double y) { return y > 0.2; });
  EXPECT_GT(static_cast<double>(above) / heights.size(), 0.4) << "share of the glint's points above epsilon";
  const std::vector<double> lifted(heights.end() - above, heights.end());  // sorted: the points above 0.2 m
  EXPECT_NEAR(lifted[lifted.size() / 2], h * (1.0 - 1.0 / 2.5), 0.1) << "median height of the glint's false points";
}

TEST(MaritimeRenderer, ScenariosAndSeaEdge) {
  for (const auto& name : MaritimeSimConfig::scenario_names()) {
    MaritimeSimConfig c = MaritimeSimConfig::scenario(name);
    c.camera.width_px = 160;
    c.camera.height_px = 120;
    const MaritimeRenderer r(c, 30);
    int obstacles = 0, distractors = 0;
    for (int i = 0; i < 30; i += 3) {
      const MaritimeFrameTruth t = r.truth(i);
      obstacles += static_cast<int>(t.obstacles.size());
      distractors += static_cast<int>(t.distractor_boxes.size());
      ASSERT_EQ(t.sea_edge.size(), 33u);
      EXPECT_DOUBLE_EQ(t.sea_edge.front().x, 0.0);
      EXPECT_DOUBLE_EQ(t.sea_edge.back().x, 159.0);
      for (const auto& b : t.distractor_boxes) EXPECT_GT(b.area(), 0.0);
    }
    SCOPED_TRACE(name);
    if (name == "empty") {
      EXPECT_EQ(obstacles, 0);
      EXPECT_GT(distractors, 0);
    } else {
      EXPECT_GT(obstacles, 0);
    }
    if (name == "reflections") {
      EXPECT_GT(distractors, 15);
    }
  }
  EXPECT_THROW(MaritimeSimConfig::scenario("harbour"), ConfigError);
  // Sea edge of a level rig without shore: the horizon row.
  const MaritimeSimConfig q = quiet_config(160, 120);
  const MaritimeFrameTruth t = MaritimeRenderer(q, 0).truth(0);
  for (const auto& p : t.sea_edge) EXPECT_NEAR(p.y, std::ceil(0.5 * (120 - 1) + 1e-9), 1.0);
}

TEST(MaritimeRenderer, ConfigValidation) {
  MaritimeSimConfig c;
  c.obstacles.min_distance_m = 30.0;
  c.obstacles.max_distance_m = 10.0;
  EXPECT_THROW(MaritimeRenderer(c, 0), ConfigError);
  c = MaritimeSimConfig();
  c.camera.baseline_m = -1.0;
  EXPECT_THROW(MaritimeRenderer(c, 0), ConfigError);
  c = MaritimeSimConfig();
  EXPECT_NEAR(c.focal_px(), 933.33, 0.01);
  EXPECT_NEAR(c.horizontal_fov_deg(), 68.8, 0.1);
  EXPECT_THROW(MaritimeRenderer(c, 0).render(-1), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::sim

namespace tidewatch::sim {
namespace {

// The wave field (evaluated with a fast sin/cos inside the renderer) against std::sin over a grid.
TEST(MaritimeRenderer, WaveHeightMatchesReference) {
  MaritimeSimConfig c;
  c.sea.wave_amplitude_m = 0.08;
  const MaritimeRenderer r(c, 0);
  ASSERT_EQ(r.scene().waves.size(), 4u);
  double max_h = 0;
  for (double x = -300; x <= 300; x += 7.3) {
    for (double z = 0.5; z <= 900; z += 11.1) {
      for (double t = 0; t < 100; t += 13.7) {
        double ref = 0;
        for (const auto& w : r.scene().waves) ref += w.amplitude_m * std::sin(w.kx * x + w.kz * z - w.omega * t + w.phase);
        ref /= 1.0 + (x * x + z * z) / (80.0 * 80.0);
        ASSERT_NEAR(r.wave_height(x, z, t), ref, 1e-9) << x << " " << z << " " << t;
        max_h = std::max(max_h, std::abs(ref));
      }
    }
  }
  EXPECT_GT(max_h, 0.05);
}

}  // namespace
}  // namespace tidewatch::sim

namespace tidewatch::sim {
namespace {

// Raw views made from the rendered pair, rectified again by the reader's path (stored R1 R2 P1 P2 ->
// cv::initUndistortRectifyMap -> remap), give back the rendered rectified views. Also: cv::stereoRectify
// on the raw calibration finds the same rotations R1 = G, R2 = G^T (the construction is consistent).
TEST(MaritimeRenderer, RawCamerasRectifyBackToTheRenderedViews) {
  MaritimeSimConfig c = MaritimeSimConfig::scenario("open");
  c.camera.width_px = 320;
  c.camera.height_px = 240;
  c.camera.sensor_noise = 0.0;
  c.output.raw_distortion_k1 = -0.12;
  c.output.raw_rotation_deg = 1.0;
  const MaritimeRenderer r(c, 0);
  const MaritimeRawCameras raw(r);
  const io::StereoCalibration calib = raw.calibration();
  ASSERT_TRUE(calib.has_rectification());
  EXPECT_FALSE(calib.is_ideal());
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(calib.M1, calib.D1, calib.M2, calib.D2, calib.image_size, calib.R, calib.T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 0);
  EXPECT_LE(cv::norm(R1, calib.R1, cv::NORM_INF), 1e-9);
  EXPECT_LE(cv::norm(R2, calib.R2, cv::NORM_INF), 1e-9);

  const MaritimeStereoFrame fr = r.render(4);
  cv::Mat left_raw, right_raw;
  raw.distort(fr.left, fr.right, left_raw, right_raw);
  const io::Rectification rect = io::compute_rectification(calib);
  cv::Mat left_back, right_back;
  io::rectify_pair(rect, left_raw, right_raw, left_back, right_back);
  EXPECT_NEAR(rect.focal_px(), r.focal_px(), 1e-9);
  EXPECT_NEAR(rect.baseline_m(), c.camera.baseline_m, 1e-12);
  const cv::Rect inner(32, 24, 256, 192);
  const auto mean_abs = [&](const cv::Mat& a, const cv::Mat& b) { return cv::norm(a(inner), b(inner), cv::NORM_L1) / (inner.area() * 3.0); };
  EXPECT_LT(mean_abs(left_back, fr.left), 4.0);
  EXPECT_LT(mean_abs(right_back, fr.right), 4.0);
  EXPECT_GT(mean_abs(left_raw, fr.left), 8.0) << "the raw view must differ from the rectified one";
}

}  // namespace
}  // namespace tidewatch::sim
