#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <iostream>
#include <map>
#include <queue>
#include <random>

#include "tidewatch/underwater/roi.hpp"

namespace tidewatch::underwater {
namespace {

double sampled_distance(const cv::Point2d& p, const cv::RotatedRect& e, int samples) {
  const double th = e.angle * CV_PI / 180.0, a = e.size.width / 2, b = e.size.height / 2;
  double best = 1e300;
  for (int i = 0; i < samples; ++i) {
    const double s = 2 * CV_PI * i / samples;
    const double x = a * std::cos(s), y = b * std::sin(s);
    const cv::Point2d q(e.center.x + std::cos(th) * x - std::sin(th) * y, e.center.y + std::sin(th) * x + std::cos(th) * y);
    best = std::min(best, std::hypot(q.x - p.x, q.y - p.y));
  }
  return best;
}

TEST(EllipseDistance, MatchesDenseSampling) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const cv::RotatedRect e(cv::Point2f(static_cast<float>(100 * U(rng)), static_cast<float>(100 * U(rng))),
                            cv::Size2f(static_cast<float>(5 + 200 * U(rng)), static_cast<float>(5 + 200 * U(rng))),
                            static_cast<float>(360 * U(rng)));
    // Points inside, outside and on the axes (the v = 0 / u = 0 branches).
    cv::Point2d p(e.center.x + (U(rng) - 0.5) * e.size.width * 1.4, e.center.y + (U(rng) - 0.5) * e.size.height * 1.4);
    if (trial % 10 == 0) p = cv::Point2d(e.center.x, e.center.y);
    const double exact = distance_to_ellipse_boundary(p, e);
    const double sampled = sampled_distance(p, e, 200000);
    EXPECT_NEAR(exact, sampled, 1e-3 + 1e-4 * std::max(e.size.width, e.size.height)) << "trial " << trial;
  }
}

TEST(CircleInEllipse, MatchesDensePerimeterSampling) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  int decided = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const cv::RotatedRect e(cv::Point2f(0, 0), cv::Size2f(static_cast<float>(20 + 150 * U(rng)), static_cast<float>(20 + 150 * U(rng))),
                            static_cast<float>(180 * U(rng)));
    const cv::Point2d c((U(rng) - 0.5) * e.size.width, (U(rng) - 0.5) * e.size.height);
    const double r = 1 + 40 * U(rng);
    bool all_inside = inside_ellipse(c, e);
    for (int i = 0; i < 4000 && all_inside; ++i) {
      const double s = 2 * CV_PI * i / 4000;
      all_inside = inside_ellipse(c + cv::Point2d(r * std::cos(s), r * std::sin(s)), e);
    }
    // Sampling cannot decide circles that touch the boundary within the sampling gap.
    const double margin = std::abs(distance_to_ellipse_boundary(c, e) - r);
    if (margin < 0.05) continue;
    ++decided;
    EXPECT_EQ(circle_inside_ellipse(c, r, e), all_inside) << "trial " << trial;
  }
  EXPECT_GT(decided, 400);
}

TEST(EllipseFit, RecoversKnownEllipse) {
  const cv::RotatedRect truth(cv::Point2f(120, 80), cv::Size2f(140, 60), 30);
  std::vector<cv::Point> pts;
  cv::ellipse2Poly(cv::Point(120, 80), cv::Size(70, 30), 30, 0, 360, 2, pts);
  const auto e = fit_ellipse_direct(pts);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->center.x, truth.center.x, 1.0);
  EXPECT_NEAR(e->center.y, truth.center.y, 1.0);
  EXPECT_NEAR(std::max(e->size.width, e->size.height), 140, 2.0);
  EXPECT_NEAR(std::min(e->size.width, e->size.height), 60, 2.0);
  EXPECT_FALSE(fit_ellipse_direct({{0, 0}, {1, 1}, {2, 2}}));
}

// The direct fit is the conic minimising sum(F(x_i)^2) / (4ac - b^2) (Fitzgibbon's criterion). Checked
// independently of the code: no random nearby conic scores lower, and OpenCV's cv::fitEllipseDirect (the
// same estimator, computed differently) never scores lower either, on noisy arcs, noisy whole ellipses
// and blob boundaries from findContours.
namespace {
using Conic = Eigen::Matrix<double, 6, 1>;
Conic conic_of(const cv::RotatedRect& e) {
  const double th = e.angle * CV_PI / 180.0, a = e.size.width / 2.0, b = e.size.height / 2.0;
  const double c = std::cos(th), s = std::sin(th), x0 = e.center.x, y0 = e.center.y;
  const double A = c * c / (a * a) + s * s / (b * b), B = 2 * c * s * (1 / (a * a) - 1 / (b * b));
  const double C = s * s / (a * a) + c * c / (b * b);
  Conic v;
  v << A, B, C, -2 * A * x0 - B * y0, -B * x0 - 2 * C * y0, A * x0 * x0 + B * x0 * y0 + C * y0 * y0 - 1;
  return v;
}
double fitzgibbon_criterion(const std::vector<cv::Point>& pts, const Conic& v) {
  double sum = 0;
  for (const auto& p : pts) {
    const double x = p.x, y = p.y;
    const double r = v(0) * x * x + v(1) * x * y + v(2) * y * y + v(3) * x + v(4) * y + v(5);
    sum += r * r;
  }
  return sum / (4 * v(0) * v(2) - v(1) * v(1));
}
}  // namespace

TEST(EllipseFit, MinimisesFitzgibbonsCriterion) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 1);
  int compared = 0, opencv_worse = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<cv::Point> pts;
    if (trial % 3 == 2) {
      cv::Mat m = cv::Mat::zeros(200, 300, CV_8UC1);
      for (int k = 0; k < 4; ++k) {
        cv::circle(m, cv::Point(100 + static_cast<int>(100 * u(rng)), 60 + static_cast<int>(80 * u(rng))),
                   15 + static_cast<int>(40 * u(rng)), cv::Scalar(255), cv::FILLED);
      }
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      for (const auto& c : contours)
        if (c.size() > pts.size()) pts = c;
    } else {
      const double cx = 50 + 500 * u(rng), cy = 50 + 300 * u(rng), a = 10 + 150 * u(rng), b = 5 + a * u(rng);
      const double th = u(rng) * CV_PI, span = trial % 3 == 0 ? 2 * CV_PI : 0.8 + 3 * u(rng);
      const int n = 20 + static_cast<int>(400 * u(rng));
      for (int i = 0; i < n; ++i) {
        const double t = span * i / n;
        const double x = a * std::cos(t), y = b * std::sin(t);
        pts.emplace_back(static_cast<int>(std::lround(cx + x * std::cos(th) - y * std::sin(th) + noise(rng))),
                         static_cast<int>(std::lround(cy + x * std::sin(th) + y * std::cos(th) + noise(rng))));
      }
    }
    const auto ours = fit_ellipse_direct(pts);
    if (!ours) continue;
    ++compared;
    const Conic best = conic_of(*ours);
    const double q = fitzgibbon_criterion(pts, best);
    // Nearby conics (relative perturbations of each coefficient) never score lower.
    for (int k = 0; k < 20; ++k) {
      Conic v = best;
      for (int j = 0; j < 6; ++j) v(j) *= 1.0 + 1e-3 * noise(rng);
      if (4 * v(0) * v(2) - v(1) * v(1) <= 0) continue;
      EXPECT_GE(fitzgibbon_criterion(pts, v), q * (1 - 1e-6)) << "trial " << trial;
    }
    const cv::RotatedRect ref = cv::fitEllipseDirect(pts);
    if (std::isfinite(ref.size.width) && ref.size.width > 0 && ref.size.height > 0) {
      const double qr = fitzgibbon_criterion(pts, conic_of(ref));
      EXPECT_LE(q, qr * (1 + 1e-5)) << "trial " << trial;
      opencv_worse += qr > q * (1 + 1e-5);
    }
  }
  EXPECT_GT(compared, 280);
  std::cout << "[ direct fit: cv::fitEllipseDirect scored worse on " << opencv_worse << " of " << compared << " point sets ]\n";
}

// Reference labelling: BFS with 8-connectivity.
TEST(FindRois, AreasCentroidsAndDepthMatchBfs) {
  std::mt19937 rng(11);
  cv::Mat mask(90, 120, CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < 12; ++i) {
    cv::circle(mask, cv::Point(static_cast<int>(rng() % 120), static_cast<int>(rng() % 90)),
               2 + static_cast<int>(rng() % 12), cv::Scalar(255), -1);
  }
  cv::Mat depth(mask.size(), CV_32FC1);
  cv::randu(depth, 0.0, 2.0);
  cv::Mat labels(mask.size(), CV_32SC1, cv::Scalar(77));  // stale values: every pixel must be rewritten
  const double min_area = 30;
  const auto rois = find_rois(mask, depth, min_area, labels);

  cv::Mat seen(mask.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat component(mask.size(), CV_32SC1, cv::Scalar(0));  // BFS component number, 1-based
  int components = 0;
  std::vector<std::tuple<int, double, double, double>> ref;  // area, cx, cy, mean depth
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<uchar>(y, x) || seen.at<uchar>(y, x)) continue;
      std::queue<cv::Point> q;
      q.push({x, y});
      seen.at<uchar>(y, x) = 1;
      ++components;
      int area = 0;
      double sx = 0, sy = 0, sd = 0;
      while (!q.empty()) {
        const cv::Point p = q.front();
        q.pop();
        ++area;
        component.at<int>(p) = components;
        sx += p.x;
        sy += p.y;
        sd += depth.at<float>(p);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const cv::Point n(p.x + dx, p.y + dy);
            if (n.x < 0 || n.y < 0 || n.x >= mask.cols || n.y >= mask.rows) continue;
            if (mask.at<uchar>(n) && !seen.at<uchar>(n)) {
              seen.at<uchar>(n) = 1;
              q.push(n);
            }
          }
      }
      if (area >= min_area) ref.emplace_back(area, sx / area, sy / area, sd / area);
    }
  std::sort(ref.begin(), ref.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  ASSERT_EQ(rois.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(rois[i].area_px, std::get<0>(ref[i]));
    if (i > 0) {
      EXPECT_GE(rois[i - 1].area_px, rois[i].area_px);
    }
  }
  // Match each region by centroid (areas may tie).
  for (const auto& r : rois) {
    bool found = false;
    for (const auto& t : ref) {
      if (std::get<0>(t) == r.area_px && std::abs(std::get<1>(t) - r.centroid_px.x) < 1e-6 &&
          std::abs(std::get<2>(t) - r.centroid_px.y) < 1e-6) {
        EXPECT_NEAR(r.mean_depth, std::get<3>(t), 1e-5);
        found = true;
      }
    }
    EXPECT_TRUE(found) << "region at " << r.centroid_px;
  }
  // The label image: 0 exactly off the mask, one label per BFS component and a different one for each.
  std::map<int, int> label_of_component, component_of_label;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int l = labels.at<int>(y, x), c = component.at<int>(y, x);
      ASSERT_EQ(l == 0, c == 0) << x << "," << y;
      if (c == 0) continue;
      ASSERT_EQ(label_of_component.emplace(c, l).first->second, l) << x << "," << y;
      ASSERT_EQ(component_of_label.emplace(l, c).first->second, c) << x << "," << y;
    }
  EXPECT_EQ(static_cast<int>(label_of_component.size()), components);
  for (const auto& r : rois) {
    EXPECT_EQ(cv::countNonZero(labels == r.label), r.area_px);
  }
}

}  // namespace
}  // namespace tidewatch::underwater
