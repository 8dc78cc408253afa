#include "tidewatch/surface/reflection_test.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tidewatch::surface {

namespace {

void require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw std::invalid_argument(std::string("reflection options: ") + field + " must be " + expected);
}

}  // namespace

bool left_pixel(const LeftImage& left, double u, double v, Eigen::Vector3d& bgr) {
  const bool mapped = !left.map_x.empty();
  const int cols = mapped ? left.map_x.cols : left.image.cols;
  const int rows = mapped ? left.map_x.rows : left.image.rows;
  const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
  if (iu < 0 || iv < 0 || iu >= cols || iv >= rows) return false;
  int ru = iu, rv = iv;
  if (mapped) {
    ru = static_cast<int>(std::lround(left.map_x.at<float>(iv, iu)));
    rv = static_cast<int>(std::lround(left.map_y.at<float>(iv, iu)));
    if (ru < 0 || rv < 0 || ru >= left.image.cols || rv >= left.image.rows) return false;
  }
  const cv::Vec3b p = left.image.at<cv::Vec3b>(rv, ru);
  bgr = Eigen::Vector3d(p[0], p[1], p[2]) / 255.0;
  return true;
}

void ColourSamples::add(const LeftImage& left, double u, double v) {
  Eigen::Vector3d p;
  if (!left_pixel(left, u, v, p)) return;
  for (int k = 0; k < 3; ++k) channel[k].push_back(p[k]);
}

bool ColourSamples::median(Eigen::Vector3d& bgr) {
  if (channel[0].size() < 8) return false;
  for (int k = 0; k < 3; ++k) {
    auto mid = channel[k].begin() + static_cast<std::ptrdiff_t>(channel[k].size() / 2);
    std::nth_element(channel[k].begin(), mid, channel[k].end());
    bgr[k] = *mid;
  }
  return true;
}

namespace {

/// Per-channel median of the water beside `box`: a grid of pixels in a strip on each side, from `from`
/// to `to` box widths off the box, over the box's rows. False with fewer than 8 pixels.
bool water_colour(const LeftImage& left, const ImageBox& box, double from, double to, Eigen::Vector3d& bgr,
                  WaterSides sides = WaterSides::kBoth) {
  constexpr int kGrid = 8;
  ColourSamples samples;
  for (const double side : {-1.0, 1.0}) {
    if ((side < 0 && sides == WaterSides::kRight) || (side > 0 && sides == WaterSides::kLeft)) continue;
    const double edge = side < 0 ? box.x : box.x + box.width;
    for (int i = 0; i < kGrid; ++i) {
      const double off = (from + (to - from) * (i + 0.5) / kGrid) * box.width;
      const double u = edge + side * std::max(1.0, off);
      for (int j = 0; j < kGrid; ++j) samples.add(left, u, box.y + box.height * (j + 0.5) / kGrid);
    }
  }
  return samples.median(bgr);
}

/// The image strip just above `box`: rows_fraction of its height (at least 3 rows), its full width.
ImageBox strip_above(const ImageBox& box, double rows_fraction) {
  const double rows = std::max(3.0, rows_fraction * box.height);
  return ImageBox{box.x, box.y - rows, box.width, rows};
}

/// Per-channel median of a kGrid x 4 grid over the middle 60 % of the columns of `strip`.
bool strip_colour(const LeftImage& left, const ImageBox& strip, Eigen::Vector3d& bgr) {
  constexpr int kGrid = 8, kRows = 4;
  ColourSamples samples;
  for (int j = 0; j < kRows; ++j) {
    const double v = strip.y + strip.height * (j + 0.5) / kRows;
    for (int i = 0; i < kGrid; ++i) samples.add(left, strip.x + strip.width * (0.2 + 0.6 * (i + 0.5) / kGrid), v);
  }
  return samples.median(bgr);
}

/// Median camera depth of the matched pixels (every 2nd) in the middle 60 % of the columns of `strip`;
/// NaN with fewer than 8 of them.
double strip_depth(const LeftImage& left, const ImageBox& strip) {
  const cv::Mat& d = left.disparity16;
  if (d.empty() || d.type() != CV_16S) return std::numeric_limits<double>::quiet_NaN();
  const int v0 = std::max(0, static_cast<int>(std::floor(strip.y)));
  const int v1 = std::min(d.rows, static_cast<int>(strip.y + strip.height));
  const int u0 = std::max(0, static_cast<int>(strip.x + 0.2 * strip.width));
  const int u1 = std::min(d.cols, static_cast<int>(strip.x + 0.8 * strip.width));
  const cv::Matx44d& q = left.q;
  std::vector<double> z;
  for (int v = v0; v < v1; v += 2) {
    const short* row = d.ptr<short>(v);
    for (int u = u0; u < u1; u += 2) {
      if (row[u] <= 0) continue;
      const double disparity = row[u] / 16.0;
      const double w = q(3, 0) * u + q(3, 1) * v + q(3, 2) * disparity + q(3, 3);
      const double depth = (q(2, 0) * u + q(2, 1) * v + q(2, 2) * disparity + q(2, 3)) / w;
      if (std::isfinite(depth) && depth > 0.0) z.push_back(depth);
    }
  }
  if (z.size() < 8) return std::numeric_limits<double>::quiet_NaN();
  auto mid = z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2);
  std::nth_element(z.begin(), mid, z.end());
  return *mid;
}

/// The candidate's box lies under the object's in mirror geometry (see the header).
bool mirror_geometry(const ImageBox& candidate, const ImageBox& object, const ReflectionOptions& o) {
  const double overlap = std::min(candidate.x + candidate.width, object.x + object.width) - std::max(candidate.x, object.x);
  if (candidate.width <= 0.0 || overlap < o.min_column_overlap * candidate.width) return false;
  if (candidate.height < o.min_mirror_height_fraction * object.height) return false;
  const double gap = std::abs(candidate.y - (object.y + object.height));
  return gap <= o.max_top_gap_fraction * object.height + o.top_gap_px;
}

}  // namespace

void validate(const ReflectionOptions& o) {
  require(o.min_range_gap_m >= 0.0, "min_range_gap_m", ">= 0");
  require(o.min_column_overlap > 0.0 && o.min_column_overlap <= 1.0, "min_column_overlap", "in (0, 1]");
  require(o.max_top_gap_fraction >= 0.0, "max_top_gap_fraction", ">= 0");
  require(o.top_gap_px >= 0.0, "top_gap_px", ">= 0");
  require(o.lower_rows_fraction > 0.0 && o.lower_rows_fraction <= 1.0, "lower_rows_fraction", "in (0, 1]");
  require(o.water_strip_from >= 0.0 && o.water_strip_from < o.water_strip_to, "water_strip_from / water_strip_to",
          "0 <= from < to");
  require(o.min_contrast > 0.0, "min_contrast", "> 0");
  require(o.min_colour_share >= 0.0 && o.min_colour_share < o.max_colour_share, "min_colour_share / max_colour_share",
          "0 <= min < max");
  require(o.max_colour_residual >= 0.0, "max_colour_residual", ">= 0");
  require(o.mirror_colour_residual >= 0.0, "mirror_colour_residual", ">= 0");
  require(o.min_mirror_height_fraction >= 0.0 && o.min_mirror_height_fraction <= 10.0, "min_mirror_height_fraction",
          "in [0, 10]");
  require(o.mirror_height_fraction > 0.0 && o.mirror_height_fraction <= 10.0, "mirror_height_fraction", "in (0, 10]");
  require(o.above_rows_fraction > 0.0, "above_rows_fraction", "> 0");
  require(o.mix_min_object_share >= 0.0 && o.mix_min_object_share <= o.mix_max_object_share,
          "mix_min_object_share / mix_max_object_share", "0 <= min <= max");
  require(o.mix_min_water_share >= 0.0 && o.mix_min_water_share <= o.mix_max_water_share,
          "mix_min_water_share / mix_max_water_share", "0 <= min <= max");
  require(o.mix_max_residual >= 0.0, "mix_max_residual", ">= 0");
  require(o.mix_min_sine > 0.0 && o.mix_min_sine <= 1.0, "mix_min_sine", "in (0, 1]");
}

bool mean_point_colour(const std::vector<Point3f>& points, const Eigen::Matrix<double, 3, 4>& p1, const LeftImage& left,
                       double min_row_px, int max_samples, Eigen::Vector3d& colour) {
  if (points.empty() || max_samples <= 0) return false;
  const std::size_t step = (points.size() + static_cast<std::size_t>(max_samples) - 1) / static_cast<std::size_t>(max_samples);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < points.size(); i += step) {
    const Eigen::Vector3d h = p1 * points[i].cast<double>().homogeneous();
    if (!(h.z() > 0.0)) continue;
    const double u = h.x() / h.z(), v = h.y() / h.z();
    if (v < min_row_px) continue;
    Eigen::Vector3d p;
    if (!left_pixel(left, u, v, p)) continue;
    sum += p;
    ++n;
  }
  if (n == 0) return false;
  colour = sum / n;
  return true;
}

ReflectionCheck check_reflection(const Obstacle& candidate, const ImageBox& b, const std::vector<Obstacle>& obstacles,
                                 const std::vector<ImageBox>& boxes, const std::vector<bool>& kept, std::size_t self,
                                 const Eigen::Matrix<double, 3, 4>& p1, const LeftImage& left,
                                 const ReflectionOptions& options, WaterSides water_sides) {
  constexpr int kSamples = 256;
  ReflectionCheck check;
  if (!options.enabled || left.image.empty() || left.image.type() != CV_8UC3) return check;
  // The object above it: the nearest (in range) of the farther kept boxes in mirror geometry.
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    if (j == self || !kept[j] || obstacles[j].range_m < candidate.range_m + options.min_range_gap_m) continue;
    if (!mirror_geometry(b, boxes[j], options)) continue;
    if (check.object < 0 || obstacles[j].range_m < obstacles[static_cast<std::size_t>(check.object)].range_m) {
      check.object = static_cast<int>(j);
    }
  }
  if (check.object < 0 && !options.use_image_above) return check;
  check.checked = true;
  Eigen::Vector3d A, B, W;
  bool have_object_colour = false;
  if (check.object >= 0) {
    const Obstacle& a = obstacles[static_cast<std::size_t>(check.object)];
    const ImageBox& ab = boxes[static_cast<std::size_t>(check.object)];
    const double lower_rows_from = ab.y + ab.height * (1.0 - options.lower_rows_fraction);
    have_object_colour = mean_point_colour(a.member_points, p1, left, lower_rows_from, kSamples, A);
  } else {
    const ImageBox strip = strip_above(b, options.above_rows_fraction);
    check.strip_depth_m = strip_depth(left, strip);
    have_object_colour = check.strip_depth_m >= candidate.centre.z() + options.min_range_gap_m &&
                         strip_colour(left, strip, A);
    // The strip must be an object, not more water: against the water beside the strip itself (the
    // water's colour changes with range, so the water beside the candidate is not the reference).
    Eigen::Vector3d water_above;
    if (have_object_colour &&
        water_colour(left, strip, options.water_strip_from, options.water_strip_to, water_above, water_sides)) {
      check.strip_contrast = (A - water_above).norm();
      have_object_colour = check.strip_contrast >= options.min_contrast;
    } else {
      have_object_colour = false;
    }
  }
  if (!have_object_colour || !mean_point_colour(candidate.member_points, p1, left, -1e300, kSamples, B) ||
      !water_colour(left, b, options.water_strip_from, options.water_strip_to, W, water_sides)) {
    return check;
  }
  check.object_bgr = A;
  check.water_bgr = W;
  check.candidate_bgr = B;
  const Eigen::Vector3d object = A - W, seen = B - W;
  check.contrast = object.norm();
  if (check.contrast < options.min_contrast) return check;
  check.colour_share = seen.dot(object) / object.squaredNorm();
  check.colour_residual = (seen - check.colour_share * object).norm() / check.contrast;
  double max_residual = options.max_colour_residual;
  if (check.object >= 0 && b.height >= options.mirror_height_fraction * boxes[static_cast<std::size_t>(check.object)].height) {
    max_residual = std::max(max_residual, options.mirror_colour_residual);
  }
  check.reflection = check.colour_share >= options.min_colour_share && check.colour_share <= options.max_colour_share &&
                     check.colour_residual <= max_residual;
  if (options.mix_test && A.cross(W).norm() >= options.mix_min_sine * A.norm() * W.norm()) {
    Eigen::Matrix<double, 3, 2> sources;
    sources << A, W;
    const Eigen::Vector2d share = (sources.transpose() * sources).ldlt().solve(sources.transpose() * B);
    check.mix_object_share = share.x();
    check.mix_water_share = share.y();
    check.mix_residual = (B - sources * share).norm() / check.contrast;
    check.reflection = check.reflection ||
                       (share.x() >= options.mix_min_object_share && share.x() <= options.mix_max_object_share &&
                        share.y() >= options.mix_min_water_share && share.y() <= options.mix_max_water_share &&
                        check.mix_residual <= options.mix_max_residual);
  }
  return check;
}

ReflectionResult drop_reflections(const std::vector<Obstacle>& obstacles,
                                  const Eigen::Matrix<double, 3, 4>& p1, double camera_height_m,
                                  const LeftImage& left, const ReflectionOptions& options, BoxResult& boxes) {
  validate(options);
  if (boxes.boxes.size() != obstacles.size() || boxes.kept.size() != obstacles.size()) {
    throw std::invalid_argument("drop_reflections: " + std::to_string(obstacles.size()) + " obstacles but " +
                                std::to_string(boxes.boxes.size()) + " boxes");
  }
  ReflectionResult result;
  result.checks.resize(obstacles.size());
  if (!options.enabled || left.image.empty() || left.image.type() != CV_8UC3) return result;
  if (!left.map_x.empty() && (left.map_x.type() != CV_32F || left.map_y.type() != CV_32F ||
                              left.map_x.size() != left.map_y.size())) {
    throw std::invalid_argument("drop_reflections: rectification maps must be two CV_32F maps of one size");
  }
  // Judged against the boxes kept before this test, so that the order of the obstacles does not matter.
  const std::vector<bool> kept = boxes.kept;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!kept[i] || !(obstacles[i].max_plane.z() < camera_height_m)) continue;
    ReflectionCheck& check = result.checks[i];
    check = check_reflection(obstacles[i], boxes.boxes[i], obstacles, boxes.boxes, kept, i, p1, left, options);
    if (check.reflection) {
      boxes.kept[i] = false;
      ++result.dropped;
    }
  }
  return result;
}

}  // namespace tidewatch::surface
