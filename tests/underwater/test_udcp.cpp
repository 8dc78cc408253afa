#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <random>
#include <stdexcept>

#include "scene_helpers.hpp"
#include "tidewatch/underwater/udcp.hpp"

namespace tidewatch::underwater {
namespace {

cv::Mat random_image(cv::Size s, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat img(s, CV_8UC3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

// Slow reference of the robust rule: sort the usable (unsaturated) pixels by dark value, take those at or
// above the value at the top fraction, average their colour.
struct RobustReference {
  double A[3] = {0, 0, 0};
  int candidates = 0;
};
RobustReference robust_by_sorting(const cv::Mat& img, const cv::Mat& dark, const UdcpOptions& o) {
  std::vector<std::pair<int, cv::Vec3b>> px;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] >= o.saturation_level || p[1] >= o.saturation_level || p[2] >= o.saturation_level) continue;
      px.emplace_back(dark.at<uchar>(y, x), p);
    }
  std::sort(px.begin(), px.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const auto wanted = static_cast<std::size_t>(std::max(1.0, std::ceil(o.robust_top_fraction * static_cast<double>(px.size()))));
  const int cut = px[wanted - 1].first;
  RobustReference ref;
  for (const auto& [d, p] : px) {
    if (d < cut) break;
    for (int c = 0; c < 3; ++c) ref.A[c] += p[c];
    ++ref.candidates;
  }
  for (double& a : ref.A) a /= ref.candidates;
  return ref;
}

TEST(DarkChannel, MatchesBruteForce) {
  const cv::Mat img = random_image({47, 31}, 3);
  for (int k : {1, 5, 15}) {
    cv::Mat dark;
    udcp_dark_channel(img, k, dark);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        int m = 255;
        for (int dy = -k / 2; dy <= k / 2; ++dy)
          for (int dx = -k / 2; dx <= k / 2; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= img.rows || xx >= img.cols) continue;
            const cv::Vec3b p = img.at<cv::Vec3b>(yy, xx);
            m = std::min({m, static_cast<int>(p[0]), static_cast<int>(p[1])});  // G and B only
          }
        ASSERT_EQ(dark.at<uchar>(y, x), m) << x << "," << y << " k=" << k;
      }
  }
}

TEST(GlobalLight, BrightestIsTheImageAtTheMaxDarkPixel) {
  cv::Mat img = testing::hazy_scene({160, 90}, 1, 4);
  img.at<cv::Vec3b>(10, 20) = cv::Vec3b(250, 240, 10);  // a bright spot, but a single pixel: the
  // 15x15 patch minimum hides it, so A comes from the open water.
  UdcpOptions o;
  o.global_light = "brightest";
  cv::Mat dark;
  udcp_dark_channel(img, 15, dark);
  const GlobalLight A = estimate_global_light(img, dark, o);
  ASSERT_TRUE(A.valid);
  double top;
  cv::minMaxLoc(dark, nullptr, &top);
  EXPECT_EQ(dark.at<uchar>(A.location), top);
  const cv::Vec3b at = img.at<cv::Vec3b>(A.location);
  EXPECT_EQ(A.A, cv::Vec3f(at[0], at[1], at[2]));
}

// The brightest rule's tie-break against a scan of every pixel: among the pixels at the maximum dark
// value, the largest B + G + R, the first in raster order; `candidates` counts them. Random dark
// channels with few levels (so the maximum ties often, in and across 32-pixel blocks) on widths that
// are and are not multiples of 32.
TEST(GlobalLight, BrightestTieBreakMatchesAScanOfEveryPixel) {
  std::mt19937 rng(11);
  for (const cv::Size size : {cv::Size(160, 90), cv::Size(161, 7), cv::Size(31, 40), cv::Size(97, 33)}) {
    for (int levels : {2, 5, 40}) {
      cv::Mat img(size, CV_8UC3), dark(size, CV_8UC1);
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(rng() % 200 + 20), static_cast<uchar>(rng() % 200 + 20),
                                              static_cast<uchar>(rng() % 200 + 20));
          dark.at<uchar>(y, x) = static_cast<uchar>(100 + rng() % levels);
        }
      UdcpOptions o;
      o.global_light = "brightest";
      const GlobalLight A = estimate_global_light(img, dark, o);
      ASSERT_TRUE(A.valid) << A.reason;
      int top = 0;
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) top = std::max<int>(top, dark.at<uchar>(y, x));
      int best = -1, count = 0;
      cv::Point at;
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          if (dark.at<uchar>(y, x) != top) continue;
          ++count;
          const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
          if (p[0] + p[1] + p[2] > best) best = p[0] + p[1] + p[2], at = {x, y};
        }
      EXPECT_EQ(A.location, at) << size << " levels " << levels;
      EXPECT_EQ(A.candidates, count) << size << " levels " << levels;
    }
  }
}

TEST(GlobalLight, RobustAveragesTopFractionWithoutSaturated) {
  cv::Mat img = testing::hazy_scene({200, 100}, 2, 3);
  // A saturated sunlit patch bright in the dark channel: "brightest" picks it, "robust" must not.
  img(cv::Rect(150, 10, 30, 30)).setTo(cv::Scalar(255, 255, 255));
  cv::Mat dark;
  udcp_dark_channel(img, 15, dark);
  UdcpOptions o;
  o.global_light = "brightest";
  const GlobalLight brightest = estimate_global_light(img, dark, o);
  EXPECT_EQ(brightest.A, cv::Vec3f(255, 255, 255));
  o.global_light = "robust";
  o.robust_top_fraction = 0.01;
  const GlobalLight robust = estimate_global_light(img, dark, o);
  ASSERT_TRUE(robust.valid);
  const RobustReference ref = robust_by_sorting(img, dark, o);
  EXPECT_EQ(robust.candidates, ref.candidates);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(robust.A[c], ref.A[c], 1e-3);
  EXPECT_LT(robust.A[0], 250);
}

// The robust rule over images and fractions whose threshold lies within the top few dark levels (noise,
// the hazy scene), many levels down (a gradient) or at 0 (a frame whose dark channel is 0 but for a
// small bright patch: every usable pixel counts), against sorting the usable pixels by dark value.
TEST(GlobalLight, RobustMatchesSortingOnEveryPath) {
  cv::Mat gradient(120, 256, CV_8UC3);
  for (int y = 0; y < gradient.rows; ++y)
    for (int x = 0; x < gradient.cols; ++x) gradient.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x), static_cast<uchar>(x), 90);
  gradient(cv::Rect(200, 0, 20, 20)).setTo(cv::Scalar(255, 255, 255));  // saturated: never counted
  cv::Mat noise = random_image({160, 90}, 7);
  const cv::Mat hazy = testing::hazy_scene({200, 100}, 2, 3);
  cv::Mat mostly_zero(100, 100, CV_8UC3, cv::Scalar(0, 120, 200));
  mostly_zero(cv::Rect(40, 40, 12, 12)).setTo(cv::Scalar(180, 170, 60));
  mostly_zero(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(255, 255, 255));  // saturated
  for (const cv::Mat* img : std::vector<const cv::Mat*>{&gradient, &noise, &hazy, &mostly_zero})
    for (double fraction : {1e-3, 0.01, 0.1}) {
      cv::Mat dark;
      udcp_dark_channel(*img, 5, dark);
      UdcpOptions o;
      o.global_light = "robust";
      o.robust_top_fraction = fraction;
      const GlobalLight got = estimate_global_light(*img, dark, o);
      ASSERT_TRUE(got.valid);
      const RobustReference ref = robust_by_sorting(*img, dark, o);
      EXPECT_EQ(got.candidates, ref.candidates) << "fraction " << fraction;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.A[c], ref.A[c], 1e-3) << "fraction " << fraction;
    }
}

TEST(GlobalLight, DarkChannelOfAnotherSizeIsAnError) {
  const cv::Mat img = testing::hazy_scene({64, 48}, 1, 2);
  cv::Mat dark(47, 64, CV_8UC1, cv::Scalar(10));
  for (const char* m : {"brightest", "robust"}) {
    UdcpOptions o;
    o.global_light = m;
    EXPECT_THROW(estimate_global_light(img, dark, o), std::invalid_argument) << m;
  }
}

TEST(GlobalLight, BlackFrameIsInvalid) {
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(0, 0, 0)), dark;
  udcp_dark_channel(img, 15, dark);
  for (const char* m : {"brightest", "robust"}) {
    UdcpOptions o;
    o.global_light = m;
    const GlobalLight A = estimate_global_light(img, dark, o);
    EXPECT_FALSE(A.valid) << m;
    EXPECT_FALSE(A.reason.empty());
  }
}

TEST(UdcpTables, CodePathMatchesFloatTransmissionAndDepth) {
  const cv::Vec3f A(180, 150, 70);
  for (double t_min : {0.05, 0.1, 0.2}) {
    const UdcpTables t = make_udcp_tables(A, t_min);
    const cv::Mat img = random_image({64, 48}, 8);
    cv::Mat code, trans;
    normalised_code(img, t, code);
    transmission_from_code(code, t, trans);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        const double n = std::min(p[1] / 150.0, p[0] / 180.0);
        const double tr = std::clamp(1.0 - n, t_min, 1.0);
        // Half a code step of I/A.
        ASSERT_NEAR(trans.at<float>(y, x), tr, 0.5 * t.code_step + 1e-6);
        const double d = -std::log(tr);
        ASSERT_NEAR(t.depth[code.at<uchar>(y, x)], d, 0.5 * t.code_step / t_min + 1e-5);
      }
    EXPECT_FLOAT_EQ(t.depth[0], 0.0f);
    EXPECT_NEAR(t.depth[255], -std::log(t_min), 1e-5);
  }
}

// The arithmetic code path against the two tables it replaces, for many global lights and t_min; and
// the whole-image code against a per-pixel table lookup.
TEST(UdcpTables, ArithmeticCodesEqualTheTables) {
  int tried = 0, arithmetic = 0;
  for (double t_min : {0.05, 0.1, 0.3})
    for (double a = 1.0; a <= 255.0; a += 0.73) {
      const auto t = make_udcp_tables(cv::Vec3f(static_cast<float>(a), static_cast<float>(256.0 - a), 100.0f), t_min);
      ++tried;
      if (!t.arithmetic) continue;
      ++arithmetic;
      for (std::uint32_t v = 0; v < 256; ++v) {
        // Independently: the rounded code of I / (A (1 - t_min)) in 255 steps, clamped. Exact ties
        // (within 2e-5 of k + 1/2) may go either way; all others must agree.
        for (int c = 0; c < 2; ++c) {
          const double exact = v / (c == 0 ? 256.0 - a : a) / (1.0 - t_min) * 255.0;
          const int table = c == 0 ? t.code_green[v] : t.code_blue[v];
          if (std::abs(exact - std::floor(exact) - 0.5) < 2e-5) continue;  // the multiplier is within 2^-25 relative
          ASSERT_EQ(table, static_cast<int>(std::min(255.0, std::floor(exact + 0.5)))) << "A " << a << " v " << v << " c " << c;
        }
      }
    }
  std::cout << "[ arithmetic code path for " << arithmetic << " of " << tried << " global lights ]\n";
  EXPECT_GT(arithmetic, tried * 9 / 10);
  cv::Mat img(37, 71, CV_8UC3);
  cv::RNG(2).fill(img, cv::RNG::UNIFORM, 0, 256);
  for (const cv::Vec3f& A : {cv::Vec3f(190, 160, 60), cv::Vec3f(3.5f, 250, 10), cv::Vec3f(255, 1, 1)}) {
    const UdcpTables t = make_udcp_tables(A, 0.1);
    cv::Mat fast, permutes, by_arithmetic, by_table;
    normalised_code(img, t, fast);
    normalised_code(img, t, permutes, CodePath::kPermutes);
    normalised_code(img, t, by_arithmetic, CodePath::kArithmetic);
    normalised_code(img, t, by_table, CodePath::kTable);
    EXPECT_EQ(cv::norm(fast, by_table, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(permutes, by_table, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(by_arithmetic, by_table, cv::NORM_INF), 0.0);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        ASSERT_EQ(by_table.at<uchar>(y, x), std::min(t.code_blue[p[0]], t.code_green[p[1]]));
      }
  }
}

}  // namespace
}  // namespace tidewatch::underwater
