#include "tidewatch/underwater/roi.hpp"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "tidewatch/core/cpu_dispatch.hpp"

namespace tidewatch::underwater {

namespace {

struct Run {
  int y, x0, x1;  // [x0, x1)
  int parent;
};

int find_root(std::vector<Run>& runs, int i) {
  while (runs[i].parent != i) {
    runs[i].parent = runs[runs[i].parent].parent;
    i = runs[i].parent;
  }
  return i;
}

// Runs of non-zero pixels of one row, skipping 8 zero bytes at a time.
void row_runs(const uchar* m, int w, int y, std::vector<Run>& out) {
  int x = 0;
  while (x < w) {
    while (x + 8 <= w) {
      std::uint64_t word;
      std::memcpy(&word, m + x, 8);
      if (word != 0) break;
      x += 8;
    }
    while (x < w && !m[x]) ++x;
    if (x >= w) break;
    const int x0 = x;
    while (x + 8 <= w) {
      std::uint64_t word;
      std::memcpy(&word, m + x, 8);
      if (word != ~0ULL) break;  // not eight 255s in a row
      x += 8;
    }
    while (x < w && m[x]) ++x;
    out.push_back({y, x0, x, static_cast<int>(out.size())});
  }
}

}  // namespace

std::vector<Roi> find_rois(const cv::Mat& safe_mask, const cv::Mat& depth, double min_area_px, cv::Mat& labels) {
  // Connected regions (8-connectivity) from the run-length form of the mask: a run touches a run of
  // the previous row when their column ranges, widened by one, overlap. Union-find over runs.
  const int w = safe_mask.cols, h = safe_mask.rows;
  std::vector<Run> runs;
  runs.reserve(static_cast<std::size_t>(h) * 4);
  std::size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < h; ++y) {
    const std::size_t begin = runs.size();
    row_runs(safe_mask.ptr<uchar>(y), w, y, runs);
    const std::size_t end = runs.size();
    std::size_t p = prev_begin;
    for (std::size_t c = begin; c < end; ++c) {
      while (p < prev_end && runs[p].x1 < runs[c].x0) ++p;  // previous run ends left of c (beyond 8-adjacency)
      for (std::size_t q = p; q < prev_end && runs[q].x0 <= runs[c].x1; ++q) {
        const int a = find_root(runs, static_cast<int>(q)), b = find_root(runs, static_cast<int>(c));
        if (a != b) runs[std::max(a, b)].parent = std::min(a, b);
      }
    }
    prev_begin = begin;
    prev_end = end;
  }
  // Accumulate per root: area, coordinate sums, depth sum, bounding box.
  struct Acc {
    long area = 0;
    double sx = 0, sy = 0, sd = 0;
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    int label = 0;
  };
  std::vector<int> acc_of(runs.size(), -1);
  std::vector<Acc> acc;
  // The label image in one pass: runs come row by row, left to right, so each row is its runs' labels
  // with the gaps between them zeroed.
  labels.create(h, w, CV_32SC1);
  int row = -1, filled_to = w;  // `row` is written up to column `filled_to`
  const auto finish_rows_before = [&](int y) {
    if (row >= 0) std::fill(labels.ptr<int>(row) + filled_to, labels.ptr<int>(row) + w, 0);
    for (int r = row + 1; r < y; ++r) std::fill(labels.ptr<int>(r), labels.ptr<int>(r) + w, 0);
  };
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const int root = find_root(runs, static_cast<int>(i));
    if (acc_of[root] < 0) {
      acc_of[root] = static_cast<int>(acc.size());
      acc.emplace_back();
      acc.back().label = static_cast<int>(acc.size());
    }
    Acc& a = acc[acc_of[root]];
    const Run& r = runs[i];
    const long len = r.x1 - r.x0;
    a.area += len;
    a.sx += 0.5 * static_cast<double>(r.x0 + r.x1 - 1) * len;
    a.sy += static_cast<double>(r.y) * len;
    if (!depth.empty()) {
      const float* d = depth.ptr<float>(r.y);
      float s = 0.0f;
      for (int x = r.x0; x < r.x1; ++x) s += d[x];
      a.sd += s;
    }
    a.x0 = std::min(a.x0, r.x0);
    a.x1 = std::max(a.x1, r.x1);
    a.y0 = std::min(a.y0, r.y);
    a.y1 = std::max(a.y1, r.y);
    if (r.y != row) {
      finish_rows_before(r.y);
      row = r.y;
      filled_to = 0;
    }
    int* l = labels.ptr<int>(r.y);
    std::fill(l + filled_to, l + r.x0, 0);
    std::fill(l + r.x0, l + r.x1, a.label);
    filled_to = r.x1;
  }
  finish_rows_before(h);
  std::vector<Roi> rois;
  for (const Acc& a : acc) {
    if (a.area < min_area_px) continue;
    Roi roi;
    roi.label = a.label;
    roi.area_px = static_cast<int>(a.area);
    roi.bbox = cv::Rect(a.x0, a.y0, a.x1 - a.x0, a.y1 - a.y0 + 1);
    roi.centroid_px = cv::Point2d(a.sx / a.area, a.sy / a.area);
    roi.mean_depth = depth.empty() ? 0.0 : a.sd / a.area;
    rois.push_back(roi);
  }
  std::sort(rois.begin(), rois.end(), [](const Roi& a, const Roi& b) {
    return a.area_px != b.area_px ? a.area_px > b.area_px : a.label < b.label;
  });
  return rois;
}

namespace {
// 255 where the label is `label`, else 0 (branch-free; SSE2 and AVX2 builds).
TIDEWATCH_CLONE_AVX2
void label_mask_row(const int* l, int n, int label, uchar* out) {
  for (int x = 0; x < n; ++x) out[x] = static_cast<uchar>(l[x] == label ? 255 : 0);
}
}  // namespace

cv::Point2d nearest_roi_pixel(const cv::Mat& labels, const Roi& roi, const cv::Point2d& p) {
  const int px = static_cast<int>(std::lround(p.x)), py = static_cast<int>(std::lround(p.y));
  if (px >= 0 && py >= 0 && px < labels.cols && py < labels.rows && labels.at<int>(py, px) == roi.label) return p;
  double best = -1;
  cv::Point2d out = p;
  for (int y = roi.bbox.y; y < roi.bbox.y + roi.bbox.height; ++y) {
    const int* l = labels.ptr<int>(y);
    const double dy = y - p.y;
    if (best >= 0 && dy * dy >= best) continue;
    for (int x = roi.bbox.x; x < roi.bbox.x + roi.bbox.width; ++x) {
      if (l[x] != roi.label) continue;
      const double dx = x - p.x, d = dx * dx + dy * dy;
      if (best < 0 || d < best) best = d, out = cv::Point2d(x, y);
    }
  }
  return out;
}

std::vector<cv::Point> roi_boundary(const cv::Mat& labels, const Roi& roi) {
  // One pixel of padding so regions touching the crop edge still get a closed contour.
  const cv::Rect box = roi.bbox;
  cv::Mat crop = cv::Mat::zeros(box.height + 2, box.width + 2, CV_8UC1);
  for (int y = 0; y < box.height; ++y) {
    label_mask_row(labels.ptr<int>(box.y + y) + box.x, box.width, roi.label, crop.ptr<uchar>(y + 1) + 1);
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
  // Fitzgibbon's direct least-squares fit in Halir and Flusser's numerically stable form: the conic
  // a x^2 + b xy + c y^2 + d x + e y + f = 0 minimising the algebraic distance subject to 4ac - b^2 = 1,
  // with the quadratic part (a, b, c) from a 3x3 eigenproblem and (d, e, f) from it. The points are
  // centred and scaled first (the fit is covariant under similarity, so this only helps the numerics).
  const double n = static_cast<double>(points.size());
  double mx = 0, my = 0;
  for (const auto& p : points) mx += p.x, my += p.y;
  mx /= n;
  my /= n;
  double spread = 0;
  for (const auto& p : points) spread += std::abs(p.x - mx) + std::abs(p.y - my);
  const double scale = spread > 0 ? 2.0 * n / spread : 1.0;
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(), s3 = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const double x = (p.x - mx) * scale, y = (p.y - my) * scale;
    const Eigen::Vector3d q(x * x, x * y, y * y), l(x, y, 1.0);
    s1 += q * q.transpose();
    s2 += q * l.transpose();
    s3 += l * l.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> s3_lu(s3);
  if (!s3_lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix3d t = -s3_lu.inverse() * s2.transpose();
  const Eigen::Matrix3d m = s1 + s2 * t;
  Eigen::Matrix3d reduced;  // C1^-1 M with C1 = [[0, 0, 2], [0, -1, 0], [2, 0, 0]]
  reduced.row(0) = m.row(2) / 2.0;
  reduced.row(1) = -m.row(1);
  reduced.row(2) = m.row(0) / 2.0;
  const Eigen::EigenSolver<Eigen::Matrix3d> eig(reduced);
  if (eig.info() != Eigen::Success) return std::nullopt;
  int pick = -1;
  double best = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = eig.eigenvectors().col(i).real();
    const double cond = 4.0 * v(0) * v(2) - v(1) * v(1);
    if (cond > best) best = cond, pick = i;
  }
  if (pick < 0) return std::nullopt;
  const Eigen::Vector3d a1 = eig.eigenvectors().col(pick).real();
  const Eigen::Vector3d a2 = t * a1;
  // Conic -> centre, semi-axes and angle (in the normalised frame, then back).
  const double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  const double det = 4.0 * A * C - B * B;
  if (!(det > 0)) return std::nullopt;
  const double x0 = (B * E - 2.0 * C * D) / det, y0 = (B * D - 2.0 * A * E) / det;
  const double f0 = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 + D * x0 + E * y0 + F;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> quad((Eigen::Matrix2d() << A, B / 2.0, B / 2.0, C).finished());
  const Eigen::Vector2d lambda = quad.eigenvalues();
  if (!(lambda(0) * f0 < 0) || !(lambda(1) * f0 < 0)) return std::nullopt;
  const double semi0 = std::sqrt(-f0 / lambda(0)) / scale, semi1 = std::sqrt(-f0 / lambda(1)) / scale;
  const Eigen::Vector2d axis0 = quad.eigenvectors().col(0);
  const cv::RotatedRect e(cv::Point2f(static_cast<float>(x0 / scale + mx), static_cast<float>(y0 / scale + my)),
                          cv::Size2f(static_cast<float>(2.0 * semi0), static_cast<float>(2.0 * semi1)),
                          static_cast<float>(std::atan2(axis0(1), axis0(0)) * 180.0 / CV_PI));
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
