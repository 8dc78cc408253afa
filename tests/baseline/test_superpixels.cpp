// SLIC wrapper and per-superpixel statistics against slow per-pixel references.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>
#include <set>

#include "tidewatch/baseline/superpixels.hpp"

namespace tidewatch::baseline {
namespace {

// Water-blue background with a sand-coloured disc and a rectangle, per-pixel noise.
cv::Mat two_colour_scene(cv::Size size, std::uint32_t seed, double noise_sigma = 4.0) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(150, 90, 20));
  cv::circle(img, {size.width / 3, size.height / 2}, size.height / 4, cv::Scalar(60, 140, 200), cv::FILLED);
  cv::rectangle(img, cv::Rect(size.width * 2 / 3, size.height / 5, size.width / 5, size.height / 2),
                cv::Scalar(60, 140, 200), cv::FILLED);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_sigma);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        auto& v = img.at<cv::Vec3b>(y, x)[c];
        v = cv::saturate_cast<unsigned char>(v + n(rng));
      }
    }
  }
  return img;
}

cv::Mat obstacle_truth(cv::Size size) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  cv::circle(m, {size.width / 3, size.height / 2}, size.height / 4, cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Rect(size.width * 2 / 3, size.height / 5, size.width / 5, size.height / 2), cv::Scalar(255),
                cv::FILLED);
  return m;
}

struct SlicCase {
  std::string algorithm;
  int region_size_px;
};

void PrintTo(const SlicCase& c, std::ostream* os) { *os << c.algorithm << " S=" << c.region_size_px; }

class SlicGrid : public ::testing::TestWithParam<SlicCase> {};

TEST_P(SlicGrid, LabelsAreContiguousCoverTheImageAndFollowTheColourEdge) {
  const SlicCase c = GetParam();
  const cv::Size size(160, 120);
  const cv::Mat lab = to_lab8(two_colour_scene(size, 7));
  SlicOptions o;
  o.algorithm = c.algorithm;
  o.region_size_px = c.region_size_px;
  const Superpixels sp = segment_superpixels(lab, o);
  ASSERT_EQ(sp.labels.type(), CV_32S);
  ASSERT_EQ(sp.labels.size(), size);
  std::set<int> used;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const int l = sp.labels.at<int>(y, x);
      ASSERT_GE(l, 0);
      ASSERT_LT(l, sp.count);
      used.insert(l);
    }
  }
  EXPECT_EQ(static_cast<int>(used.size()), sp.count) << "every label 0..count-1 is used";
  const double expected = static_cast<double>(size.area()) / (c.region_size_px * c.region_size_px);
  EXPECT_GT(sp.count, expected / 3.0);
  EXPECT_LT(sp.count, expected * 3.0);
  // Adherence to the strong colour edge: almost every pixel lies in a superpixel whose majority colour is its own.
  const cv::Mat truth = obstacle_truth(size);
  std::vector<long> obstacle(static_cast<std::size_t>(sp.count), 0), total(static_cast<std::size_t>(sp.count), 0);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const auto l = static_cast<std::size_t>(sp.labels.at<int>(y, x));
      ++total[l];
      obstacle[l] += truth.at<unsigned char>(y, x) ? 1 : 0;
    }
  }
  long minority = 0;
  for (std::size_t l = 0; l < total.size(); ++l) minority += std::min(obstacle[l], total[l] - obstacle[l]);
  EXPECT_LT(static_cast<double>(minority) / size.area(), 0.02) << c.algorithm << " S=" << c.region_size_px;
}

INSTANTIATE_TEST_SUITE_P(Algorithms, SlicGrid,
                         ::testing::Values(SlicCase{"SLIC", 10}, SlicCase{"SLICO", 10}, SlicCase{"MSLIC", 10},
                                           SlicCase{"SLICO", 6}, SlicCase{"SLICO", 16}, SlicCase{"SLIC", 20}));

TEST(Slic, RejectsBadInput) {
  SlicOptions o;
  EXPECT_THROW(segment_superpixels(cv::Mat(), o), std::invalid_argument);
  EXPECT_THROW(segment_superpixels(cv::Mat(50, 50, CV_8UC1, cv::Scalar(0)), o), std::invalid_argument);
  EXPECT_THROW(segment_superpixels(cv::Mat(30, 30, CV_8UC3, cv::Scalar(0)), o), std::invalid_argument) << "S=20 > half";
  o.algorithm = "QUICKSHIFT";
  EXPECT_THROW(segment_superpixels(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0)), o), std::invalid_argument);
}

// Random label image (not from SLIC) so the statistics are checked on arbitrary partitions.
Superpixels random_partition(cv::Size size, int count, std::mt19937& rng) {
  Superpixels sp;
  sp.count = count;
  sp.labels.create(size, CV_32S);
  std::uniform_int_distribution<int> pick(0, count - 1);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) sp.labels.at<int>(y, x) = (x / 7 + (y / 5) * 3 + pick(rng) % 2) % count;
  }
  return sp;
}

TEST(SuperpixelFeatures, MeansEqualFloatCieLabReference) {
  std::mt19937 rng(3);
  for (double w : {1.0, 0.5, 0.0}) {
    for (int count : {1, 5, 23}) {
      cv::Mat bgr(37, 53, CV_8UC3);
      cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(256));
      const Superpixels sp = random_partition(bgr.size(), count, rng);
      const auto mean = superpixel_features(sp, to_lab8(bgr), w);
      // Reference: OpenCV's float CIE Lab (L in [0, 100]) of every pixel, averaged per label.
      cv::Mat f, lab_f;
      bgr.convertTo(f, CV_32F, 1.0 / 255.0);
      cv::cvtColor(f, lab_f, cv::COLOR_BGR2Lab);
      std::vector<cv::Vec3d> sum(static_cast<std::size_t>(count), cv::Vec3d(0, 0, 0));
      std::vector<int> n(static_cast<std::size_t>(count), 0);
      for (int y = 0; y < bgr.rows; ++y) {
        for (int x = 0; x < bgr.cols; ++x) {
          const auto l = static_cast<std::size_t>(sp.labels.at<int>(y, x));
          const cv::Vec3f p = lab_f.at<cv::Vec3f>(y, x);
          sum[l] += cv::Vec3d(w * p[0], p[1], p[2]);
          ++n[l];
        }
      }
      const auto sizes = superpixel_sizes(sp);
      for (std::size_t l = 0; l < sum.size(); ++l) {
        EXPECT_EQ(sizes[l], n[l]);
        if (n[l] == 0) continue;
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR(mean[l][i], sum[l][i] / n[l], 0.8) << "label " << l << " channel " << i << " w " << w;
        }
      }
    }
  }
}

TEST(SuperpixelFreeShare, EqualsCountingReference) {
  std::mt19937 rng(11);
  for (int count : {1, 4, 17}) {
    const Superpixels sp = random_partition({41, 29}, count, rng);
    cv::Mat mask(sp.labels.size(), CV_8U);
    cv::randu(mask, 0, 256);
    const auto share = superpixel_free_share(sp, mask);
    for (int l = 0; l < count; ++l) {
      int free = 0, all = 0;
      for (int y = 0; y < mask.rows; ++y) {
        for (int x = 0; x < mask.cols; ++x) {
          if (sp.labels.at<int>(y, x) != l) continue;
          ++all;
          free += mask.at<unsigned char>(y, x) >= 128 ? 1 : 0;
        }
      }
      EXPECT_DOUBLE_EQ(share[static_cast<std::size_t>(l)], all ? static_cast<double>(free) / all : 0.0);
    }
    std::vector<unsigned char> flags(static_cast<std::size_t>(count));
    for (auto& f : flags) f = static_cast<unsigned char>(rng() % 2);
    const cv::Mat painted = paint_superpixels(sp, flags);
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) {
        EXPECT_EQ(painted.at<unsigned char>(y, x), flags[static_cast<std::size_t>(sp.labels.at<int>(y, x))] ? 255 : 0);
      }
    }
  }
}

TEST(SuperpixelStats, SizeMismatchThrows) {
  std::mt19937 rng(1);
  const Superpixels sp = random_partition({20, 20}, 3, rng);
  EXPECT_THROW(superpixel_free_share(sp, cv::Mat(21, 20, CV_8U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(superpixel_features(sp, cv::Mat(20, 19, CV_8UC3, cv::Scalar(0)), 1.0), std::invalid_argument);
  EXPECT_THROW(paint_superpixels(sp, {1, 0}), std::invalid_argument);
  Superpixels bad = sp;
  bad.labels = sp.labels.clone();
  bad.labels.at<int>(3, 4) = 3;  // == count
  EXPECT_THROW(superpixel_sizes(bad), std::invalid_argument);
  EXPECT_THROW(superpixel_free_share(bad, cv::Mat(20, 20, CV_8U, cv::Scalar(0))), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::baseline
