// The escape point: centre of mass of the free region with a free safety circle, against an independent
// flood-fill reference; the detector's escape against its own free mask; steer() into the controller.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/draw.hpp"
#include "tidewatch/baseline/escape.hpp"
#include "tidewatch/baseline/training.hpp"

namespace tidewatch::baseline {
namespace {

struct Region {
  long area = 0;
  double cx = 0, cy = 0;
};

// 8-connected components of mask >= 128 by breadth-first flood fill, in raster order of first pixel.
std::vector<Region> reference_regions(const cv::Mat& mask) {
  cv::Mat seen(mask.size(), CV_8U, cv::Scalar(0));
  std::vector<Region> out;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<unsigned char>(y, x) < 128 || seen.at<unsigned char>(y, x)) continue;
      Region r;
      double sx = 0, sy = 0;
      std::queue<cv::Point> q;
      q.push({x, y});
      seen.at<unsigned char>(y, x) = 1;
      while (!q.empty()) {
        const cv::Point p = q.front();
        q.pop();
        ++r.area;
        sx += p.x;
        sy += p.y;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = p.x + dx, ny = p.y + dy;
            if (nx < 0 || ny < 0 || nx >= mask.cols || ny >= mask.rows) continue;
            if (mask.at<unsigned char>(ny, nx) < 128 || seen.at<unsigned char>(ny, nx)) continue;
            seen.at<unsigned char>(ny, nx) = 1;
            q.push({nx, ny});
          }
        }
      }
      r.cx = sx / r.area;
      r.cy = sy / r.area;
      out.push_back(r);
    }
  }
  return out;
}

bool reference_circle_free(const cv::Mat& mask, double cx, double cy, double r) {
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r && mask.at<unsigned char>(y, x) < 128) return false;
    }
  }
  return true;
}

cv::Mat random_blobs(cv::Size size, std::mt19937& rng) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  std::uniform_int_distribution<int> ux(0, size.width - 1), uy(0, size.height - 1), ur(3, size.height / 3), n(1, 6);
  const int blobs = n(rng);
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(ux(rng), uy(rng));
    if (i % 3 == 2) {
      cv::circle(m, c, ur(rng) / 2, cv::Scalar(0), cv::FILLED);  // a hole / obstacle inside free space
    } else if (i % 2 == 0) {
      cv::circle(m, c, ur(rng), cv::Scalar(255), cv::FILLED);
    } else {
      cv::ellipse(m, c, {ur(rng), ur(rng) / 2 + 1}, 30.0 * i, 0, 360, cv::Scalar(255), cv::FILLED);
    }
  }
  return m;
}

struct EscapeCase {
  std::string region;
  double radius_px;
  bool require_circle_free;
  int max_candidates;
};

void PrintTo(const EscapeCase& c, std::ostream* os) {
  *os << c.region << " r=" << c.radius_px << " circle=" << c.require_circle_free << " max=" << c.max_candidates;
}

class EscapeGrid : public ::testing::TestWithParam<EscapeCase> {};

TEST_P(EscapeGrid, MatchesFloodFillCentroidReference) {
  const EscapeCase c = GetParam();
  EscapeOptions o;
  o.region = c.region;
  o.require_circle_free = c.require_circle_free;
  o.max_candidates = c.max_candidates;
  std::mt19937 rng(static_cast<std::uint32_t>(c.radius_px * 10 + c.max_candidates));
  int found = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const cv::Mat mask = random_blobs({96, 64}, rng);
    // Reference candidates.
    std::vector<Region> regions;
    const double min_area = 3.14159265358979323846 * c.radius_px * c.radius_px;
    if (c.region == "all") {
      Region all;
      double sx = 0, sy = 0;
      for (int y = 0; y < mask.rows; ++y) {
        for (int x = 0; x < mask.cols; ++x) {
          if (mask.at<unsigned char>(y, x) < 128) continue;
          ++all.area;
          sx += x;
          sy += y;
        }
      }
      if (all.area > 0) {
        all.cx = sx / all.area;
        all.cy = sy / all.area;
        regions.push_back(all);
      }
    } else {
      regions = reference_regions(mask);
      std::stable_sort(regions.begin(), regions.end(), [](const Region& a, const Region& b) { return a.area > b.area; });
    }
    regions.erase(std::remove_if(regions.begin(), regions.end(), [&](const Region& r) { return r.area < min_area; }),
                  regions.end());
    bool ref_found = false;
    Region ref;
    int tried = 0;
    for (const auto& r : regions) {
      if (tried >= c.max_candidates) break;
      ++tried;
      if (c.require_circle_free && !reference_circle_free(mask, r.cx, r.cy, c.radius_px)) continue;
      ref_found = true;
      ref = r;
      break;
    }
    const EscapeSearch got = find_escape(mask, o, c.radius_px);
    ASSERT_EQ(got.found, ref_found) << "trial " << trial;
    EXPECT_EQ(got.regions, static_cast<int>(regions.size()));
    EXPECT_EQ(got.candidates_tried, tried);
    if (ref_found) {
      ++found;
      EXPECT_NEAR(got.escape_px.x, ref.cx, 1e-9) << "trial " << trial;
      EXPECT_NEAR(got.escape_px.y, ref.cy, 1e-9) << "trial " << trial;
      EXPECT_DOUBLE_EQ(got.region_area_px, static_cast<double>(ref.area));
      if (c.require_circle_free) {
        EXPECT_TRUE(circle_in_free(mask, got.escape_px, c.radius_px));
      }
    }
  }
  EXPECT_GT(found, 0) << "the grid case never finds an escape: it checks nothing";
}

INSTANTIATE_TEST_SUITE_P(Options, EscapeGrid,
                         ::testing::Values(EscapeCase{"largest", 3.0, true, 8}, EscapeCase{"largest", 6.0, true, 8},
                                           EscapeCase{"largest", 6.0, true, 1}, EscapeCase{"largest", 4.0, false, 8},
                                           EscapeCase{"all", 3.0, true, 8}, EscapeCase{"all", 5.0, false, 1}));

TEST(CircleInFree, EqualsBruteForceIncludingFractionalCentresAndImageEdges) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ux(-5.0, 45.0), uy(-5.0, 35.0), ur(0.5, 9.0);
  for (int trial = 0; trial < 300; ++trial) {
    const cv::Mat mask = random_blobs({40, 30}, rng);
    const double cx = ux(rng), cy = uy(rng), r = ur(rng);
    EXPECT_EQ(circle_in_free(mask, {cx, cy}, r), reference_circle_free(mask, cx, cy, r))
        << "trial " << trial << " c=(" << cx << "," << cy << ") r=" << r;
  }
}

TEST(FindEscape, NoFreeSpaceAndBadOptions) {
  EscapeOptions o;
  EXPECT_FALSE(find_escape(cv::Mat(50, 50, CV_8U, cv::Scalar(0)), o, 5.0).found);
  o.region = "biggest";
  EXPECT_THROW(find_escape(cv::Mat(50, 50, CV_8U, cv::Scalar(0)), o, 5.0), std::invalid_argument);
}

// ---- the detector end to end, and steer() ------------------------------------------------------------

TEST(Detector, EscapeIsTheCentroidOfItsOwnFreeMaskAndSteersLikeTheController) {
  SuperpixelConfig config;
  config.frame.width_px = 160;
  config.frame.height_px = 120;
  config.slic.region_size_px = 10;
  // Train: water everywhere except a sand block on the right.
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(150, 90, 20));
  cv::Mat mask(120, 160, CV_8U, cv::Scalar(255));
  cv::rectangle(img, cv::Rect(100, 0, 60, 120), cv::Scalar(60, 140, 200), cv::FILLED);
  cv::rectangle(mask, cv::Rect(100, 0, 60, 120), cv::Scalar(0), cv::FILLED);
  const WaterModel model = train_water_model({{img, mask, "train"}}, config).model;
  const SuperpixelDetector detector(config, model);
  underwater::ControlOptions control;
  ThrusterOptions thrusters;
  underwater::EscapeController via_steer(control, thrusters), direct(control, thrusters);

  for (int left : {0, 20, 60}) {
    // Sand on the left from x = left-20..left, water elsewhere; a frame twice the working size.
    cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(150, 90, 20));
    if (left > 0) cv::rectangle(frame, cv::Rect(0, 0, 2 * left, 240), cv::Scalar(60, 140, 200), cv::FILLED);
    const SuperpixelFrameResult r = detector.process(frame);
    ASSERT_EQ(r.frame.size, cv::Size(160, 120));
    ASSERT_EQ(r.frame.free_mask.size(), cv::Size(160, 120));
    const std::vector<Region> regions = reference_regions(r.frame.free_mask);
    ASSERT_FALSE(regions.empty());
    const auto largest = std::max_element(regions.begin(), regions.end(),
                                          [](const Region& a, const Region& b) { return a.area < b.area; });
    ASSERT_TRUE(r.frame.escape_found) << "left " << left;
    EXPECT_NEAR(r.frame.escape_px.x, largest->cx, 1e-9);
    EXPECT_NEAR(r.frame.escape_px.y, largest->cy, 1e-9);
    // The free region is (about) x >= left: its centroid near ((left + 159) / 2, 59.5).
    EXPECT_NEAR(r.frame.escape_px.x, (left + 159) / 2.0, 3.0);
    EXPECT_NEAR(r.frame.escape_px.y, 59.5, 2.0);
    EXPECT_DOUBLE_EQ(r.frame.radius_px, 20.0 * 160 / 640);
    EXPECT_DOUBLE_EQ(r.frame.surge_error, config.escape.surge_error);
    EXPECT_FALSE(r.frame.times.empty());
    EXPECT_GE(r.frame.total_ms(), 0.0);

    const ControlOutput a = steer(via_steer, r.frame);
    const ControlOutput b = direct.update_roi(r.frame.escape_px, config.escape.surge_error, r.frame.size);
    EXPECT_EQ(a.source, EscapeSource::kRoi);
    EXPECT_EQ(a.escape_px, b.escape_px);
    EXPECT_EQ(a.thrusters.pwm_us, b.thrusters.pwm_us);
  }
  // All obstacle: the upward escape.
  const SuperpixelFrameResult none = detector.process(cv::Mat(120, 160, CV_8UC3, cv::Scalar(60, 140, 200)));
  EXPECT_FALSE(none.frame.escape_found);
  EXPECT_EQ(cv::countNonZero(none.frame.free_mask), 0);
  const ControlOutput up = steer(via_steer, none.frame);
  const ControlOutput up_ref = direct.update_no_roi(none.frame.size);
  EXPECT_EQ(up.source, EscapeSource::kUpwardFallback);
  EXPECT_EQ(up.thrusters.pwm_us, up_ref.thrusters.pwm_us);
  EXPECT_EQ(steer(via_steer, AvoidanceFrame{}).source, EscapeSource::kNeutral);
  EXPECT_THROW(detector.process(cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::baseline

namespace tidewatch::baseline {
namespace {

TEST(Pipeline, ControlEqualsSteeringTheDetectorResultAndBadFramesAreNeutral) {
  SuperpixelConfig config;
  config.frame.width_px = 160;
  config.frame.height_px = 120;
  config.slic.region_size_px = 10;
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(150, 90, 20));
  cv::Mat mask(120, 160, CV_8U, cv::Scalar(255));
  cv::rectangle(img, cv::Rect(0, 0, 60, 120), cv::Scalar(60, 140, 200), cv::FILLED);
  cv::rectangle(mask, cv::Rect(0, 0, 60, 120), cv::Scalar(0), cv::FILLED);
  const WaterModel model = train_water_model({{img, mask, "t"}}, config).model;
  underwater::UnderwaterConfig uw;
  SuperpixelPipeline pipeline(config, model, uw.control, uw.thrusters);
  const SuperpixelDetector detector(config, model);
  underwater::EscapeController reference(uw.control, uw.thrusters);
  cv::Mat shifted(120, 160, CV_8UC3, cv::Scalar(150, 90, 20));
  cv::rectangle(shifted, cv::Rect(100, 0, 60, 120), cv::Scalar(60, 140, 200), cv::FILLED);
  int index = 0;
  for (const cv::Mat* f : {&img, &shifted, &img}) {
    const SuperpixelFrameResult r = pipeline.process(*f, index, index / 30.0);
    const SuperpixelFrameResult d = detector.process(*f);
    const ControlOutput want = steer(reference, d.frame);
    EXPECT_TRUE(r.processed);
    EXPECT_EQ(r.index, index);
    EXPECT_TRUE(r.valid_escape());
    EXPECT_EQ(r.control.escape_px, want.escape_px) << "frame " << index << " (stable average over frames)";
    EXPECT_EQ(r.control.thrusters.pwm_us, want.thrusters.pwm_us);
    EXPECT_EQ(r.frame.times.back().stage, "control");
    ++index;
  }
  for (const cv::Mat& bad : {cv::Mat(), cv::Mat(120, 160, CV_8UC1, cv::Scalar(0))}) {
    const SuperpixelFrameResult r = pipeline.process(bad, 9);
    EXPECT_FALSE(r.processed);
    EXPECT_FALSE(r.failure.empty());
    EXPECT_EQ(r.control.source, EscapeSource::kNeutral);
    EXPECT_EQ(r.control.thrusters.pwm_us, std::vector<int>(3, uw.thrusters.pwm_neutral_us));
  }
}

TEST(Draw, DotsCarryTheClassAndTheCircleIsDrawn) {
  SuperpixelConfig config;
  config.frame.width_px = 160;
  config.frame.height_px = 120;
  config.slic.region_size_px = 10;
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(150, 90, 20));
  cv::Mat mask(120, 160, CV_8U, cv::Scalar(255));
  cv::rectangle(img, cv::Rect(0, 0, 60, 120), cv::Scalar(60, 140, 200), cv::FILLED);
  cv::rectangle(mask, cv::Rect(0, 0, 60, 120), cv::Scalar(0), cv::FILLED);
  const SuperpixelDetector detector(config, train_water_model({{img, mask, "t"}}, config).model);
  const SuperpixelFrameResult r = detector.process(img);
  ASSERT_TRUE(r.frame.escape_found);
  const DrawStyle style;
  const cv::Mat pic = draw_superpixel_result(img, r, style);
  ASSERT_EQ(pic.size(), r.frame.size);
  // Reference centroids by brute force over the labels.
  for (int k = 0; k < r.superpixels.count; ++k) {
    double sx = 0, sy = 0, n = 0;
    for (int y = 0; y < r.labels_px.rows; ++y) {
      for (int x = 0; x < r.labels_px.cols; ++x) {
        if (r.labels_px.at<int>(y, x) != k) continue;
        sx += x;
        sy += y;
        ++n;
      }
    }
    const cv::Point c(static_cast<int>(std::lround(sx / n)), static_cast<int>(std::lround(sy / n)));
    // The escape circle is drawn last and may cover a dot.
    if (std::abs(std::hypot(c.x - r.frame.escape_px.x, c.y - r.frame.escape_px.y) - r.frame.radius_px) < 4.0) continue;
    const cv::Scalar want = r.is_free[static_cast<std::size_t>(k)] ? style.free : style.obstacle;
    const cv::Vec3b px = pic.at<cv::Vec3b>(c);
    EXPECT_EQ(px, cv::Vec3b(static_cast<unsigned char>(want[0]), static_cast<unsigned char>(want[1]),
                            static_cast<unsigned char>(want[2])))
        << "superpixel " << k;
  }
  const cv::Point e(static_cast<int>(std::lround(r.frame.escape_px.x + r.frame.radius_px)),
                    static_cast<int>(std::lround(r.frame.escape_px.y)));
  const cv::Vec3b ring = pic.at<cv::Vec3b>(e);
  EXPECT_GT(ring[1], 100);  // yellow-ish (anti-aliased)
  EXPECT_GT(ring[2], 100);
  EXPECT_LT(ring[0], 100);
}

}  // namespace
}  // namespace tidewatch::baseline
