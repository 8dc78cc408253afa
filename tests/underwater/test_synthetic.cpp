// The pipeline against the synthetic renderer's ground truth (the stream's acceptance checks).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tidewatch/sim/underwater_stream.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::underwater {
namespace {

// Average ranks (ties share their mean rank), then Pearson on ranks.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j);
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mean_rank;
    i = j + 1;
  }
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const auto ra = ranks(a), rb = ranks(b);
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / ra.size();
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / rb.size();
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(SpearmanHelper, KnownValues) {
  EXPECT_NEAR(spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0, 1e-12);
  EXPECT_NEAR(spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  EXPECT_NEAR(spearman({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5}), 0.8, 1e-12);  // 1 - 6*4/(5*24)
}

sim::UnderwaterSimConfig clean_sim(int seed) {
  sim::UnderwaterSimConfig c;
  c.seed = seed;
  c.particles = false;
  return c;
}

// The criterion: mean Spearman >= 0.9 on frames without particles, for both global-light rules
// (measured: brightest 0.939, robust 0.922 on seed 3). The robust A sits a little lower than the paper's
// because its A is a few DN below the maximum, so more far pixels clamp at t_min and tie. The row prior
// ("lower in the image is nearer", D = -y) is printed beside it for comparison.
struct SpearmanCase {
  std::string light;
  int seed;
  double min_mean;
};
class SyntheticSpearman : public ::testing::TestWithParam<SpearmanCase> {};

TEST_P(SyntheticSpearman, RelativeDepthRankCorrelatesWithTrueRange) {
  sim::SyntheticUnderwaterStream stream(clean_sim(GetParam().seed));
  UnderwaterConfig cfg;
  cfg.udcp.global_light = GetParam().light;
  UnderwaterPipeline pipeline(cfg);
  sim::UnderwaterFrame f;
  std::vector<double> rho, rho_row;
  for (int i = 0; i < 60 && stream.next(f); i += 1) {
    if (i % 3) continue;  // every third frame
    const auto r = pipeline.process(f.bgr, f.index, f.time_s);
    ASSERT_TRUE(r.processed) << r.failure;
    std::vector<double> d, g, row;
    // Subsample pixels; open water (+inf) ranks as the farthest.
    for (int y = 0; y < r.depth.rows; y += 4)
      for (int x = 0; x < r.depth.cols; x += 4) {
        const float range = f.range_m.at<float>(y, x);
        d.push_back(r.depth.at<float>(y, x));
        g.push_back(std::isfinite(range) ? range : 1e6);
        row.push_back(-y);
      }
    rho.push_back(spearman(d, g));
    rho_row.push_back(spearman(row, g));
  }
  ASSERT_FALSE(rho.empty());
  const double mean = std::accumulate(rho.begin(), rho.end(), 0.0) / rho.size();
  const double worst = *std::min_element(rho.begin(), rho.end());
  const double row_mean = std::accumulate(rho_row.begin(), rho_row.end(), 0.0) / rho_row.size();
  std::printf("Spearman(D, range), seed %d, %s A: mean %.3f, worst %.3f over %zu frames (row prior: %.3f)\n",
              GetParam().seed, GetParam().light.c_str(), mean, worst, rho.size(), row_mean);
  EXPECT_GE(mean, GetParam().min_mean);
}

INSTANTIATE_TEST_SUITE_P(GlobalLight, SyntheticSpearman,
                         ::testing::Values(SpearmanCase{"brightest", 3, 0.9}, SpearmanCase{"robust", 3, 0.9}),
                         [](const ::testing::TestParamInfo<SpearmanCase>& p) {
                           return p.param.light + "_seed" + std::to_string(p.param.seed);
                         });

TEST(Synthetic, EscapeCircleLiesInTrueFreeSpace) {
  UnderwaterConfig cfg;
  int eligible = 0, inside = 0, found = 0;
  for (int seed : {1, 2}) {
    sim::SyntheticUnderwaterStream stream(clean_sim(seed));
    UnderwaterPipeline pipeline(cfg);
    sim::UnderwaterFrame f;
    for (int i = 0; i < 90 && stream.next(f); ++i) {
      const auto r = pipeline.process(f.bgr, f.index, f.time_s);
      ASSERT_TRUE(r.processed);
      // Eligible: the true free space holds a disk of radius r somewhere.
      cv::Mat gt;
      cv::resize(f.free_mask, gt, r.depth.size(), 0, 0, cv::INTER_NEAREST);
      cv::Mat dist;
      cv::distanceTransform(gt, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
      double max_dist;
      cv::minMaxLoc(dist, nullptr, &max_dist);
      if (max_dist <= r.sizes.radius_px) continue;
      ++eligible;
      if (!r.valid_escape()) continue;
      ++found;
      cv::Mat circle = cv::Mat::zeros(gt.size(), CV_8UC1);
      cv::circle(circle, r.control.escape_px, static_cast<int>(r.sizes.radius_px), cv::Scalar(255), -1);
      const int outside = cv::countNonZero(circle & ~gt);
      inside += outside == 0;
    }
  }
  std::printf("escape circle in true free space: %d of %d eligible frames (%d with a valid escape)\n", inside,
              eligible, found);
  ASSERT_GT(eligible, 20);
  EXPECT_GE(inside, 0.95 * eligible);
}

TEST(Synthetic, FrameWithoutFreeRegionGivesFallback) {
  // A dark rock wall 1.5 m ahead with a slit of open water too narrow for the safety circle.
  // (A frame filled by one uniform surface and no water at all cannot be told from open water by
  // any rule relative to A; docs/underwater.md.)
  sim::UnderwaterSimConfig sc = clean_sim(5);
  sim::Seabed bed;
  bed.z_m = -3.0;
  const Eigen::Vector3d rock(0.06, 0.1, 0.12);
  const sim::UnderwaterWorld world({sim::Primitive::box(Eigen::Vector3d(1.5, 10.04, -1), Eigen::Vector3d(0.3, 10, 10), 0.0, rock),
                                    sim::Primitive::box(Eigen::Vector3d(1.5, -10.04, -1), Eigen::Vector3d(0.3, 10, 10), 0.0, rock)},
                                   bed, 0.0);
  sim::UnderwaterRenderer renderer(sc);
  sim::CameraPose pose;
  pose.position_m = Eigen::Vector3d(0.0, 0.0, -1.0);
  const auto f = renderer.render(world, pose, 0, 0.0);
  UnderwaterPipeline pipeline(UnderwaterConfig{});
  const auto r = pipeline.process(f.bgr);
  ASSERT_GT(cv::countNonZero(f.free_mask), 0) << "the slit should show open water";
  cv::Mat dist;
  cv::distanceTransform(f.free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double widest;
  cv::minMaxLoc(dist, nullptr, &widest);
  ASSERT_LT(widest, r.sizes.radius_px) << "test scene: no true free region of radius r";
  EXPECT_TRUE(r.fallback());
  EXPECT_EQ(r.control.setpoints.surge, 0.0);
}

}  // namespace
}  // namespace tidewatch::underwater

namespace tidewatch::underwater {
namespace {

// Marine snow near the camera is bright: the paper's brightest-pixel A picks it up and the free space
// shrinks; the robust A (the default) keeps escaping safely.
TEST(Synthetic, ParticlesDoNotBreakTheDefaultGlobalLight) {
  sim::UnderwaterSimConfig sc;
  sc.seed = 12;
  sc.particles = true;
  sim::SyntheticUnderwaterStream stream(sc);
  UnderwaterPipeline pipeline(UnderwaterConfig{});
  sim::UnderwaterFrame f;
  int safe = 0, frames = 0;
  for (int i = 0; i < 60 && stream.next(f); ++i, ++frames) {
    const auto r = pipeline.process(f.bgr, f.index, f.time_s);
    if (!r.valid_escape()) continue;
    cv::Mat circle = cv::Mat::zeros(f.free_mask.size(), CV_8UC1);
    cv::circle(circle, r.control.escape_px, static_cast<int>(r.sizes.radius_px), cv::Scalar(255), -1);
    safe += cv::countNonZero(circle & ~f.free_mask) == 0;
  }
  EXPECT_GE(safe, 0.9 * frames) << safe << " of " << frames;
}

}  // namespace
}  // namespace tidewatch::underwater

namespace tidewatch::underwater {
namespace {

// The coarse analysis grid (frame.analysis_step) against the paper's full-resolution analysis.
class AnalysisStep : public ::testing::TestWithParam<int> {};

TEST_P(AnalysisStep, AgreesWithFullResolutionAndStaysSafe) {
  UnderwaterConfig full, coarse;
  coarse.frame.analysis_step = GetParam();
  sim::SyntheticUnderwaterStream stream(clean_sim(21));
  UnderwaterPipeline a(full), b(coarse);
  sim::UnderwaterFrame f;
  int frames = 0, safe = 0, same_decision = 0;
  double disagreement = 0;
  for (int i = 0; i < 60 && stream.next(f); ++i, ++frames) {
    const auto ra = a.process(f.bgr, f.index, f.time_s);
    const auto rb = b.process(f.bgr, f.index, f.time_s);
    ASSERT_EQ(rb.depth.cols, (640 - GetParam() / 2 - 1) / GetParam() + 1);
    cv::Mat up;
    cv::resize(rb.free_mask, up, ra.free_mask.size(), 0, 0, cv::INTER_NEAREST);
    disagreement += cv::countNonZero(up != ra.free_mask) / static_cast<double>(up.total());
    same_decision += ra.valid_escape() == rb.valid_escape();
    if (rb.valid_escape()) {
      cv::Mat circle = cv::Mat::zeros(f.free_mask.size(), CV_8UC1);
      cv::circle(circle, rb.control.escape_px, static_cast<int>(rb.sizes.radius_px), cv::Scalar(255), -1);
      safe += cv::countNonZero(circle & ~f.free_mask) == 0;
    }
  }
  std::printf("analysis_step %d: free-mask disagreement %.2f%%, same decision %d/%d, safe escapes %d/%d\n", GetParam(),
              100 * disagreement / frames, same_decision, frames, safe, frames);
  EXPECT_LT(disagreement / frames, 0.03);
  EXPECT_GE(same_decision, 0.9 * frames);
  EXPECT_GE(safe, 0.9 * frames);
}

INSTANTIATE_TEST_SUITE_P(Steps, AnalysisStep, ::testing::Values(2, 4));

}  // namespace
}  // namespace tidewatch::underwater
