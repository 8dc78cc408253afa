#include "tidewatch/underwater/roi.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace tidewatch::underwater {

std::vector<Roi> find_rois(const cv::Mat& safe_mask, const cv::Mat& depth, double min_area_px, cv::Mat& labels) {
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(safe_mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Roi> rois;
  std::vector<int> index_of(n, -1);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area_px) continue;
    Roi r;
    r.label = i;
    r.area_px = area;
    r.bbox = cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                      stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    r.centroid_px = cv::Point2d(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
    index_of[i] = static_cast<int>(rois.size());
    rois.push_back(r);
  }
  if (!rois.empty() && !depth.empty()) {
    std::vector<double> sum(rois.size(), 0.0);
    for (const auto& r : rois) {
      for (int y = r.bbox.y; y < r.bbox.y + r.bbox.height; ++y) {
        const int* l = labels.ptr<int>(y);
        const float* d = depth.ptr<float>(y);
        double s = 0.0;
        for (int x = r.bbox.x; x < r.bbox.x + r.bbox.width; ++x) {
          if (l[x] == r.label) s += d[x];
        }
        sum[index_of[r.label]] += s;
      }
    }
    for (std::size_t i = 0; i < rois.size(); ++i) rois[i].mean_depth = sum[i] / rois[i].area_px;
  }
  std::sort(rois.begin(), rois.end(), [](const Roi& a, const Roi& b) {
    return a.area_px != b.area_px ? a.area_px > b.area_px : a.label < b.label;
  });
  return rois;
}

std::vector<cv::Point> roi_boundary(const cv::Mat& labels, const Roi& roi) {
  // One pixel of padding so regions touching the crop edge still get a closed contour.
  const cv::Rect box = roi.bbox;
  cv::Mat crop = cv::Mat::zeros(box.height + 2, box.width + 2, CV_8UC1);
  for (int y = 0; y < box.height; ++y) {
    const int* l = labels.ptr<int>(box.y + y) + box.x;
    uchar* c = crop.ptr<uchar>(y + 1) + 1;
    for (int x = 0; x < box.width; ++x) c[x] = l[x] == roi.label ? 255 : 0;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(crop, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Point> out;
  std::size_t best = 0;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() > contours[best].size()) best = i;
  }
  if (contours.empty()) return out;
  out.reserve(contours[best].size());
  for (const auto& p : contours[best]) out.emplace_back(p.x - 1 + box.x, p.y - 1 + box.y);
  return out;
}

std::optional<cv::RotatedRect> fit_ellipse_direct(const std::vector<cv::Point>& points) {
  if (points.size() < 5) return std::nullopt;
  const cv::RotatedRect e = cv::fitEllipseDirect(points);
  if (!std::isfinite(e.center.x) || !std::isfinite(e.center.y) || !std::isfinite(e.size.width) ||
      !std::isfinite(e.size.height) || !std::isfinite(e.angle) || e.size.width <= 0 || e.size.height <= 0) {
    return std::nullopt;
  }
  return e;
}

namespace {

// p in the ellipse's own frame: axes along x (semi-axis a) and y (semi-axis b).
cv::Point2d to_ellipse_frame(const cv::Point2d& p, const cv::RotatedRect& e) {
  const double th = e.angle * CV_PI / 180.0;
  const double dx = p.x - e.center.x;
  const double dy = p.y - e.center.y;
  return {std::cos(th) * dx + std::sin(th) * dy, -std::sin(th) * dx + std::cos(th) * dy};
}

// Distance from (u, v), u, v >= 0, to the ellipse x^2/a^2 + y^2/b^2 = 1 with a >= b > 0 (Eberly).
double distance_first_quadrant(double a, double b, double u, double v) {
  if (v > 0) {
    if (u > 0) {
      // Root of F(t) = (a u / (t + a^2))^2 + (b v / (t + b^2))^2 - 1 on t > -b^2, by bisection.
      const double z0 = u / a, z1 = v / b;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (a / b) * (a / b);
      // Eberly's normalised form: s in [s0, s1], F(s) = (r0 z0/(s + r0))^2 + (z1/(s + 1))^2 - 1.
      double s0 = z1 - 1.0;
      double s1 = g < 0 ? 0.0 : std::hypot(r0 * z0, z1) - 1.0;
      double s = 0.0;
      for (int i = 0; i < 200; ++i) {
        s = 0.5 * (s0 + s1);
        if (s == s0 || s == s1) break;
        const double n0 = r0 * z0 / (s + r0), n1 = z1 / (s + 1.0);
        const double f = n0 * n0 + n1 * n1 - 1.0;
        if (f > 0) {
          s0 = s;
        } else if (f < 0) {
          s1 = s;
        } else {
          break;
        }
      }
      const double x = r0 * u / (s + r0);
      const double y = v / (s + 1.0);
      return std::hypot(x - u, y - v);
    }
    return std::abs(v - b);  // u == 0: the nearest point is the co-vertex
  }
  // v == 0
  const double num = a * u;
  const double den = a * a - b * b;
  if (num < den) {
    const double xa = num / den;
    const double x = a * xa;
    const double y = b * std::sqrt(std::max(0.0, 1.0 - xa * xa));
    return std::hypot(x - u, y);
  }
  return std::abs(u - a);
}

}  // namespace

bool inside_ellipse(const cv::Point2d& p, const cv::RotatedRect& e) {
  const cv::Point2d q = to_ellipse_frame(p, e);
  const double a = e.size.width / 2.0, b = e.size.height / 2.0;
  if (a <= 0 || b <= 0) return false;
  return (q.x / a) * (q.x / a) + (q.y / b) * (q.y / b) <= 1.0;
}

double distance_to_ellipse_boundary(const cv::Point2d& p, const cv::RotatedRect& e) {
  cv::Point2d q = to_ellipse_frame(p, e);
  double a = e.size.width / 2.0, b = e.size.height / 2.0;
  if (a < b) {  // make the x axis the major one
    std::swap(a, b);
    q = cv::Point2d(q.y, -q.x);
  }
  if (b <= 0) return std::hypot(q.x, q.y);
  return distance_first_quadrant(a, b, std::abs(q.x), std::abs(q.y));
}

bool circle_inside_ellipse(const cv::Point2d& c, double r, const cv::RotatedRect& e) {
  return inside_ellipse(c, e) && distance_to_ellipse_boundary(c, e) >= r;
}

}  // namespace tidewatch::underwater
