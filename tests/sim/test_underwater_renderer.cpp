// UnderwaterRenderer and SyntheticUnderwaterStream: image formation (Eq. 4) against a formula evaluated
// here, ground truth against direct ray casts, determinism, and the UDCP prior on the rendered scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_stream.hpp"

namespace tidewatch::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Clean optics: no particles, noise, flicker or caustics.
UnderwaterSimConfig clean_config(int w = 96, int h = 54) {
  UnderwaterSimConfig c;
  c.width_px = w;
  c.height_px = h;
  c.particles = false;
  c.noise_sigma_dn = 0.0;
  c.flicker_amplitude = 0.0;
  c.caustics_amplitude = 0.0;
  return c;
}

// A wall facing the camera (face at x = d), filling the view of a camera at (0, 0, -3) looking along +x.
UnderwaterWorld wall_world(double d, const Eigen::Vector3d& albedo) {
  Primitive wall = Primitive::box({d + 0.5, 0.0, -15.5}, {0.5, 60.0, 15.0}, 0.0, albedo);
  wall.texture_amplitude = 0.0;
  Seabed seabed;
  seabed.enabled = false;
  return UnderwaterWorld({wall}, seabed, 0.0);
}

int expected_dn(double v) { return static_cast<int>(std::clamp(std::lround(v * 255.0), 0L, 255L)); }

struct PatchCase {
  double distance_m;
  std::vector<double> eta;
  Eigen::Vector3d albedo;
};

class FlatPatch : public ::testing::TestWithParam<PatchCase> {};

TEST_P(FlatPatch, IntensityFollowsEquation4) {
  const PatchCase& pc = GetParam();
  UnderwaterSimConfig c = clean_config();
  c.hfov_deg = 60.0;
  c.eta_bgr_per_m = pc.eta;
  const UnderwaterRenderer renderer(c);
  const UnderwaterWorld world = wall_world(pc.distance_m, pc.albedo);
  CameraPose pose;
  pose.position_m = {0.0, 0.0, -3.0};
  const UnderwaterFrame f = renderer.render(world, pose, 0, 0.0);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  ASSERT_EQ(f.bgr.size(), cv::Size(c.width_px, c.height_px));
  // Pinhole model written out here: focal length from the horizontal field of view.
  const double focal = 0.5 * c.width_px / std::tan(0.5 * c.hfov_deg * kPi / 180.0);
  int max_err = 0;
  for (int v = 0; v < c.height_px; ++v) {
    for (int u = 0; u < c.width_px; ++u) {
      const Eigen::Vector3d dir =
          Eigen::Vector3d(focal, 0.5 * c.width_px - (u + 0.5), 0.5 * c.height_px - (v + 0.5)).normalized();
      const double range = pc.distance_m / dir.x();
      const double z = -3.0 + range * dir.z();
      ASSERT_NEAR(f.range_m.at<float>(v, u), range, 1e-4 * range);
      ASSERT_EQ(f.free_mask.at<std::uint8_t>(v, u), range > c.free_distance_m ? 255 : 0);
      for (int ch = 0; ch < 3; ++ch) {
        // Vertical face: only the diffuse share of the light; sunlight attenuated over the depth -z.
        const double J = pc.albedo[ch] * c.illumination * c.ambient_fraction * std::exp(-pc.eta[ch] * (-z));
        const double t = std::exp(-pc.eta[ch] * range);
        const double I = J * t + c.global_light_bgr[ch] * (1.0 - t);
        max_err = std::max(max_err, std::abs(f.bgr.at<cv::Vec3b>(v, u)[ch] - expected_dn(I)));
      }
    }
  }
  EXPECT_LE(max_err, 1);
}

INSTANTIATE_TEST_SUITE_P(
    Grid, FlatPatch,
    ::testing::Values(PatchCase{1.0, {0.24, 0.20, 0.65}, {0.05, 0.10, 0.40}},
                      PatchCase{2.5, {0.24, 0.20, 0.65}, {0.6, 0.6, 0.6}},
                      PatchCase{6.0, {0.24, 0.20, 0.65}, {0.05, 0.10, 0.40}},
                      PatchCase{3.0, {0.10, 0.10, 0.10}, {0.3, 0.02, 0.2}},
                      PatchCase{1.5, {0.50, 0.30, 1.00}, {0.9, 0.9, 0.9}},
                      PatchCase{5.0, {0.05, 0.40, 0.80}, {0.2, 0.4, 0.8}}));

TEST(Renderer, RedAttenuatesMost) {
  // Contrast against the veiling light, far patch over near patch, per channel: red loses most.
  const UnderwaterSimConfig c = clean_config();
  const UnderwaterRenderer renderer(c);
  CameraPose pose;
  pose.position_m = {0.0, 0.0, -3.0};
  const Eigen::Vector3d white(0.9, 0.9, 0.9);
  const cv::Vec3b near = renderer.render(wall_world(1.0, white), pose, 0, 0.0).bgr.at<cv::Vec3b>(27, 48);
  const cv::Vec3b far = renderer.render(wall_world(6.0, white), pose, 0, 0.0).bgr.at<cv::Vec3b>(27, 48);
  double ratio[3];
  for (int ch = 0; ch < 3; ++ch) {
    const double a = 255.0 * c.global_light_bgr[ch];
    ratio[ch] = std::abs(far[ch] - a) / std::max(1.0, std::abs(near[ch] - a));
  }
  EXPECT_LT(ratio[2], ratio[0]);
  EXPECT_LT(ratio[2], ratio[1]);
  EXPECT_GT(c.eta_bgr_per_m[2], std::max(c.eta_bgr_per_m[0], c.eta_bgr_per_m[1]));
}

TEST(Renderer, OpenWaterIsGlobalLight) {
  const UnderwaterSimConfig c = clean_config();
  const UnderwaterRenderer renderer(c);
  Seabed none;
  none.enabled = false;
  const UnderwaterWorld empty({}, none, 0.0);
  const UnderwaterFrame f = renderer.render(empty, CameraPose{}, 0, 0.0);
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<cv::Mat> planes;
    cv::split(f.bgr, planes);
    double lo, hi;
    cv::minMaxLoc(planes[ch], &lo, &hi);
    EXPECT_EQ(lo, expected_dn(c.global_light_bgr[ch]));
    EXPECT_EQ(hi, expected_dn(c.global_light_bgr[ch]));
  }
  EXPECT_EQ(cv::countNonZero(f.free_mask), c.width_px * c.height_px);
  EXPECT_EQ(cv::countNonZero(f.range_m == std::numeric_limits<float>::infinity()), c.width_px * c.height_px);
}

TEST(Renderer, FlickerModulatesTheLightOverTime) {
  UnderwaterSimConfig c = clean_config();
  c.flicker_amplitude = 0.2;
  const UnderwaterRenderer renderer(c);
  Seabed none;
  none.enabled = false;
  const UnderwaterWorld empty({}, none, 0.0);
  double lo = 1e9, hi = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double g = renderer.render(empty, CameraPose{}, k, k * 0.1).bgr.at<cv::Vec3b>(0, 0)[1];
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  const double a = 255.0 * c.global_light_bgr[1];
  EXPECT_GE(lo, a * (1.0 - c.flicker_amplitude) - 1.0);
  EXPECT_LE(hi, a * (1.0 + c.flicker_amplitude) + 1.0);
  EXPECT_GT(hi - lo, 0.15 * a);
}

TEST(Renderer, PoseAxesAsDocumented) {
  // A sphere ahead-left (+y): left half of the image at yaw 0; centred when looking along +y (yaw +90 deg).
  UnderwaterSimConfig c = clean_config();
  const UnderwaterRenderer renderer(c);
  Seabed none;
  none.enabled = false;
  const UnderwaterWorld left({Primitive::sphere({3.0, 1.5, 0.0}, 0.4, {0.05, 0.05, 0.05})}, none, 10.0);
  CameraPose pose;
  UnderwaterFrame f = renderer.render(left, pose, 0, 0.0);
  const cv::Rect left_half(0, 0, c.width_px / 2, c.height_px), right_half(c.width_px / 2, 0, c.width_px / 2, c.height_px);
  EXPECT_GT(cv::countNonZero(f.free_mask(left_half) == 0), 10);
  EXPECT_EQ(cv::countNonZero(f.free_mask(right_half) == 0), 0);
  pose.yaw_rad = kPi / 2;
  pose.position_m = {3.0, 0.0, 0.0};
  f = renderer.render(left, pose, 0, 0.0);
  EXPECT_NEAR(f.range_m.at<float>(c.height_px / 2, c.width_px / 2), 1.1, 0.02);
  // Above the camera (+z): centred with pitch +90 deg (nose up).
  const UnderwaterWorld above({Primitive::sphere({0.0, 0.0, 3.0}, 0.8, {0.05, 0.05, 0.05})}, none, 10.0);
  pose = CameraPose{};
  pose.pitch_rad = kPi / 2;
  f = renderer.render(above, pose, 0, 0.0);
  EXPECT_NEAR(f.range_m.at<float>(c.height_px / 2, c.width_px / 2), 2.2, 0.02);
  // Roll > 0 lowers the camera's right side, so the scene turns the other way in the image: an object to
  // the right of centre appears higher.
  const UnderwaterWorld right({Primitive::sphere({5.0, -1.5, 0.0}, 0.3, {0.05, 0.05, 0.05})}, none, 10.0);
  pose = CameraPose{};
  const cv::Mat level = renderer.render(right, pose, 0, 0.0).free_mask == 0;
  pose.roll_rad = 0.3;
  const cv::Mat rolled = renderer.render(right, pose, 0, 0.0).free_mask == 0;
  const cv::Moments ml = cv::moments(level, true), mr = cv::moments(rolled, true);
  ASSERT_GT(ml.m00, 0.0);
  ASSERT_GT(mr.m00, 0.0);
  EXPECT_LT(mr.m01 / mr.m00, ml.m01 / ml.m00 - 2.0);  // image v grows downwards
}

// Every pixel's range against a direct cast through the world's grid (checks the renderer's tile culling).
void expect_ranges_match_cast(const UnderwaterRenderer& renderer, const UnderwaterWorld& world,
                              const CameraPose& pose, const UnderwaterFrame& f) {
  const UnderwaterSimConfig& c = renderer.config();
  const Eigen::Matrix3d R = pose.rotation();
  int mismatches = 0;
  for (int v = 0; v < c.height_px; ++v) {
    for (int u = 0; u < c.width_px; ++u) {
      const double ref = world.cast(pose.position_m, R * renderer.pixel_ray_body(u, v), nullptr, c.max_range_m);
      const float got = f.range_m.at<float>(v, u);
      ASSERT_FALSE(std::isnan(got));
      const bool same = std::isfinite(ref) ? std::abs(got - ref) <= 1e-5 * std::max(1.0, ref) : std::isinf(got);
      mismatches += same ? 0 : 1;
      const bool free = !std::isfinite(ref) || ref > c.free_distance_m;
      ASSERT_EQ(f.free_mask.at<std::uint8_t>(v, u), free ? 255 : 0);
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(Renderer, RangeAndMaskMatchDirectCastsOnStreamFrames) {
  UnderwaterSimConfig c = clean_config(128, 72);
  c.seed = 5;
  SyntheticUnderwaterStream stream(c);
  const UnderwaterRenderer renderer(c);
  for (int index : {0, 300, 1320, 2208, 2900, 5000}) {
    const UnderwaterFrame f = stream.frame(index);
    expect_ranges_match_cast(renderer, stream.world(), f.pose, f);
  }
}

TEST(Renderer, RangeMatchesDirectCastsFromRandomPoses) {
  // Vehicle-like use: random poses in a course and in the pool, some right next to obstacles.
  const UnderwaterSimConfig c = clean_config(80, 45);
  const UnderwaterRenderer renderer(c);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const UnderwaterWorld& world : {UnderwaterWorld::course(2, CourseOptions{}), UnderwaterWorld::pool()}) {
    for (int k = 0; k < 12; ++k) {
      CameraPose pose;
      pose.position_m = {world.x_min_m + (world.x_max_m - world.x_min_m) * u(rng),
                         world.y_min_m + (world.y_max_m - world.y_min_m) * u(rng),
                         world.seabed().z_m + (world.surface_z_m() - world.seabed().z_m) * u(rng)};
      pose.yaw_rad = 2.0 * kPi * u(rng);
      pose.pitch_rad = 1.2 * (u(rng) - 0.5);
      pose.roll_rad = 0.6 * (u(rng) - 0.5);
      expect_ranges_match_cast(renderer, world, pose, renderer.render(world, pose, k, 0.0));
    }
  }
}

TEST(Stream, DeterministicBySeed) {
  UnderwaterSimConfig c;
  c.width_px = 96;
  c.height_px = 54;
  c.seed = 3;
  c.frames = 3;
  SyntheticUnderwaterStream a(c), b(c);
  UnderwaterFrame fa, fb;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(a.next(fa));
    ASSERT_TRUE(b.next(fb));
    EXPECT_EQ(fa.index, i);
    EXPECT_DOUBLE_EQ(fa.time_s, i / c.frame_rate_hz);
    EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fa.free_mask, fb.free_mask, cv::NORM_INF), 0.0);
  }
  EXPECT_FALSE(a.next(fa));
  // Random access gives the same frame as sequential reading.
  SyntheticUnderwaterStream d(c);
  EXPECT_EQ(cv::norm(d.frame(2).bgr, fa.bgr, cv::NORM_INF), 0.0);
  d.seek(1);
  ASSERT_TRUE(d.next(fb));
  EXPECT_EQ(fb.index, 1);
  c.seed = 4;
  SyntheticUnderwaterStream e(c);
  EXPECT_GT(cv::norm(e.frame(2).bgr, fa.bgr, cv::NORM_L1), 1000.0);
}

TEST(Stream, NoiseHasTheConfiguredSigmaAndParticlesLeaveGroundTruthAlone) {
  UnderwaterSimConfig c = clean_config(160, 90);
  c.seed = 2;
  const UnderwaterFrame clean = SyntheticUnderwaterStream(c).frame(100);
  c.noise_sigma_dn = 4.0;
  const UnderwaterFrame noisy = SyntheticUnderwaterStream(c).frame(100);
  cv::Mat diff;
  cv::subtract(noisy.bgr, clean.bgr, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 4.0, 0.4);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  c.noise_sigma_dn = 0.0;
  c.particles = true;
  c.particle_density_per_m3 = 20.0;
  const UnderwaterFrame snowy = SyntheticUnderwaterStream(c).frame(100);
  EXPECT_EQ(cv::norm(snowy.range_m, clean.range_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(snowy.free_mask, clean.free_mask, cv::NORM_INF), 0.0);
  // Marine snow is brighter than the water behind it.
  cv::Mat gray_snow, gray_clean;
  cv::cvtColor(snowy.bgr, gray_snow, cv::COLOR_BGR2GRAY);
  cv::cvtColor(clean.bgr, gray_clean, cv::COLOR_BGR2GRAY);
  const int brighter = cv::countNonZero(gray_snow > gray_clean + 3);
  const int darker = cv::countNonZero(gray_snow + 3 < gray_clean);
  EXPECT_GT(brighter, 30);
  EXPECT_LT(darker, brighter / 5);
}

TEST(Stream, SeesBothFreeAndBlockedViews) {
  UnderwaterSimConfig c = clean_config(64, 36);
  c.seed = 5;
  SyntheticUnderwaterStream s(c);
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < 3000; i += 25) {
    const UnderwaterFrame f = s.frame(i);
    const double free = cv::countNonZero(f.free_mask) / static_cast<double>(f.free_mask.total());
    lo = std::min(lo, free);
    hi = std::max(hi, free);
  }
  EXPECT_LT(lo, 0.1);
  EXPECT_GT(hi, 0.9);
}

// ---- the UDCP prior on the rendered scenes ------------------------------------------------------------

// Average ranks (ties share the mean rank).
std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<int> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * (i + j);
    i = j + 1;
  }
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n, mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Straightforward UDCP (Eq. 5-7): dark channel of min(G, B) over a square patch, A at its brightest
// pixel, t = 1 - min_patch min_c I_c / A_c clamped to [0.1, 1], D = -log t.
cv::Mat udcp_depth(const cv::Mat& bgr, int patch) {
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  cv::Mat gb = cv::min(ch[0], ch[1]);
  cv::Mat dark;
  cv::erode(gb, dark, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(patch, patch)));
  cv::Point at;
  cv::minMaxLoc(dark, nullptr, nullptr, nullptr, &at);
  const cv::Vec3b A = bgr.at<cv::Vec3b>(at);
  cv::Mat norm_min(bgr.size(), CV_32F);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
      norm_min.at<float>(v, u) = std::min(p[0] / std::max(1.0f, float(A[0])), p[1] / std::max(1.0f, float(A[1])));
    }
  cv::Mat m;
  cv::erode(norm_min, m, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(patch, patch)));
  cv::Mat D(bgr.size(), CV_32F);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) D.at<float>(v, u) = -std::log(std::clamp(1.0f - m.at<float>(v, u), 0.1f, 1.0f));
  return D;
}

// Spearman correlation of the UDCP depth and the true range over frames 0, 500, ..., 2500 of a stream.
// D saturates at -log(t_min) = log 10: every surface beyond d_sat = log(10) / eta (for the channel of the
// dark channel with the smaller eta) looks the same to any UDCP estimate, so ranges beyond it are ranked
// as ties, like D. (Unclamped, the same frames give a mean of 0.95, worst 0.85.)
std::vector<double> udcp_rank_correlations(UnderwaterSimConfig c, const std::vector<int>& seeds) {
  const double d_sat = std::log(10.0) / std::min(c.eta_bgr_per_m[0], c.eta_bgr_per_m[1]);
  std::vector<double> out;
  for (int seed : seeds) {
    c.seed = seed;
    SyntheticUnderwaterStream s(c);
    for (int i = 0; i < 3000; i += 500) {
      const UnderwaterFrame f = s.frame(i);
      const cv::Mat D = udcp_depth(f.bgr, 7);  // the paper's 15 px patch at 640 px, scaled to 320 px
      std::vector<double> d, r;
      for (int v = 0; v < D.rows; v += 2)
        for (int u = 0; u < D.cols; u += 2) {
          d.push_back(D.at<float>(v, u));
          r.push_back(std::min<double>(f.range_m.at<float>(v, u), d_sat));
        }
      out.push_back(spearman(d, r));
    }
  }
  return out;
}

UnderwaterSimConfig prior_config() {
  // Default optics (flicker, caustics, sensor noise) but no particles, as in the pipeline's test.
  UnderwaterSimConfig c;
  c.width_px = 320;
  c.height_px = 180;
  c.particles = false;
  return c;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

TEST(Prior, UdcpDepthRanksLikeTrueRangeOnParticleFreeFrames) {
  const std::vector<double> rho = udcp_rank_correlations(prior_config(), {1, 5});
  const double worst = *std::min_element(rho.begin(), rho.end());
  std::printf("UDCP vs range: mean Spearman %.3f, worst %.3f over %zu frames\n", mean(rho), worst, rho.size());
  EXPECT_GE(mean(rho), 0.9);
  EXPECT_GE(worst, 0.8);
}

TEST(Prior, BrightObstaclesBreakIt) {
  // The prior's failure mode, made visible: obstacles bright in every channel (bright_fraction = 1).
  UnderwaterSimConfig c = prior_config();
  const double normal = mean(udcp_rank_correlations(c, {1}));
  c.bright_fraction = 1.0;
  const double bright = mean(udcp_rank_correlations(c, {1}));
  std::printf("UDCP vs range: mean Spearman %.3f with dark obstacles, %.3f with bright ones\n", normal, bright);
  EXPECT_LT(bright, normal - 0.04);
}

TEST(Prior, PoolFloorIsWhiteInEveryChannel) {
  // The paper's pool: the white floor is bright in G and B (and R), so the UDCP reads it as far water.
  const UnderwaterSimConfig c = clean_config(128, 72);
  const UnderwaterRenderer renderer(c);
  const UnderwaterWorld pool = UnderwaterWorld::pool();
  CameraPose pose;
  pose.position_m = pool.start_m;
  pose.pitch_rad = -0.35;
  const UnderwaterFrame f = renderer.render(pool, pose, 0, 0.0);
  int floor_pixels = 0, bright = 0;
  for (int v = 0; v < c.height_px; ++v)
    for (int u = 0; u < c.width_px; ++u) {
      Hit hit;
      pool.cast(pose.position_m, pose.rotation() * renderer.pixel_ray_body(u, v), &hit, c.max_range_m);
      if (!hit.seabed) continue;
      ++floor_pixels;
      EXPECT_LT(hit.distance_m, 3.4);
      const cv::Vec3b p = f.bgr.at<cv::Vec3b>(v, u);
      const bool b = p[0] >= 0.95 * 255 * c.global_light_bgr[0] && p[1] >= 0.95 * 255 * c.global_light_bgr[1] &&
                     p[2] >= 2.0 * 255 * c.global_light_bgr[2];
      bright += b;
    }
  EXPECT_GT(floor_pixels, c.width_px * c.height_px / 4);
  EXPECT_GE(bright, 0.95 * floor_pixels);
}

}  // namespace
}  // namespace tidewatch::sim
