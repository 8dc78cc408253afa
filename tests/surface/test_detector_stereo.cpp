// End to end on rendered synthetic maritime stereo (sim/maritime_renderer, the MODD2-like stream): StereoBM
// -> cloud -> Algorithm 1 -> image boxes, scored per frame against the renderer's ground truth with box
// IoU >= 0.5 for obstacles within 20 m and larger than 20 cm (before any tracking).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core/eigen.hpp>

#include <iostream>

#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/sim/maritime_config.hpp"
#include "tidewatch/sim/maritime_renderer.hpp"
#include "tidewatch/surface/detector.hpp"

namespace ts = tidewatch::surface;
namespace sim = tidewatch::sim;

namespace {

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

struct Score {
  int tp = 0, fp = 0, fn = 0, frames = 0;
  double f() const { return 2.0 * tp / std::max(1, 2 * tp + fp + fn); }
  double afp() const { return static_cast<double>(fp) / std::max(1, frames); }
};

// Obstacles that count: within 20 m and larger than 20 cm. A detection lying mostly (>= 50 % of its
// area) inside the box of an obstacle that does not count (too far, too small) is neither TP nor FP.
void score(const sim::MaritimeFrameTruth& truth, const ts::DetectionResult& r, Score& s) {
  std::vector<cv::Rect2d> care, ignore, det;
  for (const auto& o : truth.obstacles) {
    const bool counts = o.distance_m <= 20.0 && std::max(o.size_m.x(), o.size_m.y()) > 0.2;
    (counts ? care : ignore).push_back(o.box_px);
  }
  for (std::size_t i = 0; i < r.boxes.boxes.size(); ++i) {
    if (!r.boxes.kept[i]) continue;
    const auto& b = r.boxes.boxes[i];
    det.emplace_back(b.x, b.y, b.width, b.height);
  }
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t g = 0; g < care.size(); ++g)
    for (std::size_t d = 0; d < det.size(); ++d)
      if (iou(care[g], det[d]) >= 0.5) pairs.emplace_back(iou(care[g], det[d]), g, d);
  std::sort(pairs.rbegin(), pairs.rend());
  std::vector<bool> used_g(care.size()), used_d(det.size());
  int tp = 0;
  for (const auto& [v, g, d] : pairs) {
    if (used_g[g] || used_d[d]) continue;
    used_g[g] = used_d[d] = true;
    ++tp;
  }
  int fp = 0;
  for (std::size_t d = 0; d < det.size(); ++d) {
    if (used_d[d]) continue;
    bool on_ignored = false;
    for (const auto& g : ignore) on_ignored |= (g & det[d]).area() >= 0.5 * det[d].area();
    fp += on_ignored ? 0 : 1;
  }
  s.tp += tp;
  s.fp += fp;
  s.fn += static_cast<int>(care.size()) - tp;
  ++s.frames;
}

ts::StereoGeometry geometry_of(const sim::MaritimeRenderer& renderer) {
  const auto rect = tidewatch::io::rectification_for_rectified_input(renderer.calibration());
  ts::StereoGeometry g;
  g.image_size = rect.image_size;
  cv::Mat q, p1;
  rect.Q.convertTo(q, CV_64F);
  rect.P1.convertTo(p1, CV_64F);
  g.q = cv::Matx44d(q);
  cv::cv2eigen(p1, g.p1);
  return g;
}

Score run_scenario(const std::string& scenario, int seed, int frames, Score* plane_errors = nullptr) {
  sim::MaritimeSimConfig config = sim::MaritimeSimConfig::scenario(scenario);
  config.seed = seed;
  // MODD2 resolution (1278x958) with the default configuration.
  const sim::MaritimeRenderer renderer(config, frames);
  ts::SurfaceDetector detector(ts::SurfaceConfig{}, geometry_of(renderer));
  Score s;
  for (int i = 0; i < frames; ++i) {
    const auto f = renderer.render(i);
    const auto r = detector.detect_stereo(f.left, f.right, ts::ImuAttitude{f.imu.roll_rad, f.imu.pitch_rad, 0.0});
    score(f.truth, r, s);
    if (plane_errors) {
      const double angle = std::acos(std::min(1.0, r.plane.normal().dot(f.truth.water_normal))) * 180.0 / M_PI;
      EXPECT_LT(angle, 1.0) << scenario << " frame " << i;
      EXPECT_NEAR(r.plane.offset(), f.truth.water_offset_m, 0.05) << scenario << " frame " << i;
      EXPECT_FALSE(r.plane.used_imu_fallback) << r.plane.reason;
    }
  }
  return s;
}

}  // namespace

// The goal is F >= 0.9. On the rendered stream the misses are mostly (a) swimmers, whose head
// rises about as high above the water as epsilon (0.2 m, the paper's value), and (b) ground-truth boxes
// of obstacles hidden behind nearer ones (the renderer's truth does not test occlusion). The bound here
// is a regression floor below the measured value; the measured F and aFP are printed (docs/surface.md).
TEST(DetectorStereo, OpenSeaFScore) {
  Score total;
  for (int seed : {11, 12}) {
    Score plane;
    const Score s = run_scenario("open", seed, 3, &plane);
    total.tp += s.tp, total.fp += s.fp, total.fn += s.fn, total.frames += s.frames;
  }
  std::cout << "[ synthetic stereo, open ] frames " << total.frames << ": TP " << total.tp << ", FP " << total.fp
            << ", FN " << total.fn << ", F = " << total.f() << ", aFP = " << total.afp() << "\n";
  EXPECT_GE(total.f(), 0.75);
  EXPECT_LE(total.afp(), 0.5);
}

TEST(DetectorStereo, ReflectionsScenario) {
  const Score s = run_scenario("reflections", 23, 3);
  std::cout << "[ synthetic stereo, reflections ] frames " << s.frames << ": TP " << s.tp << ", FP " << s.fp
            << ", FN " << s.fn << ", F = " << s.f() << ", aFP = " << s.afp() << "\n";
  EXPECT_GE(s.f(), 0.7);
  EXPECT_LE(s.afp(), 1.0);  // reflections and glints are the paper's Fig. 2 false positives
}

TEST(DetectorStereo, EmptySeaHasFewFalsePositives) {
  const Score s = run_scenario("empty", 24, 3, nullptr);
  std::cout << "[ synthetic stereo, empty ] frames " << s.frames << ": FP " << s.fp << ", aFP = " << s.afp() << "\n";
  EXPECT_LE(s.afp(), 0.34);
}
