#include "tidewatch/surface/stereo_cloud.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tidewatch::surface {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

[[noreturn]] void bad(const std::string& field, const std::string& value, const std::string& expected) {
  throw std::invalid_argument("stereo options: " + field + " = " + value + ": expected " + expected);
}

cv::Mat to_grey(const cv::Mat& img) {
  if (img.type() == CV_8UC1) return img;
  cv::Mat g;
  if (img.type() == CV_8UC3) {
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  } else if (img.type() == CV_8UC4) {
    cv::cvtColor(img, g, cv::COLOR_BGRA2GRAY);
  } else {
    throw std::invalid_argument("stereo: expected an 8-bit grey or colour image, got type " +
                                std::to_string(img.type()));
  }
  return g;
}

}  // namespace

void validate(const StereoOptions& o) {
  if (o.matcher != "bm" && o.matcher != "sgbm" && o.matcher != "sgbm_3way") bad("matcher", o.matcher, "bm, sgbm or sgbm_3way");
  if (o.num_disparities < 16 || o.num_disparities > 512 || o.num_disparities % 16 != 0)
    bad("num_disparities", std::to_string(o.num_disparities), "a multiple of 16 in [16, 512]");
  if (o.min_disparity < -256 || o.min_disparity > 256) bad("min_disparity", std::to_string(o.min_disparity), "[-256, 256]");
  const int min_block = o.matcher == "bm" ? 5 : 1;
  if (o.block_size_px < min_block || o.block_size_px > 51 || o.block_size_px % 2 == 0)
    bad("block_size_px", std::to_string(o.block_size_px), "odd in [" + std::to_string(min_block) + ", 51]");
  if (o.uniqueness_ratio < 0 || o.uniqueness_ratio > 100) bad("uniqueness_ratio", std::to_string(o.uniqueness_ratio), "[0, 100]");
  if (o.texture_threshold < 0 || o.texture_threshold > 1000) bad("texture_threshold", std::to_string(o.texture_threshold), "[0, 1000]");
  if (o.pre_filter_cap < 1 || o.pre_filter_cap > 63) bad("pre_filter_cap", std::to_string(o.pre_filter_cap), "[1, 63]");
  if (o.speckle_window_size_px < 0 || o.speckle_window_size_px > 10000)
    bad("speckle_window_size_px", std::to_string(o.speckle_window_size_px), "[0, 10000]");
  if (!(o.speckle_range_px >= 0.0 && o.speckle_range_px <= 64.0))
    bad("speckle_range_px", std::to_string(o.speckle_range_px), "[0, 64]");
  if (o.point_stride_px < 1 || o.point_stride_px > 16) bad("point_stride_px", std::to_string(o.point_stride_px), "[1, 16]");
  if (!(o.min_range_m >= 0.0 && o.min_range_m < o.max_range_m))
    bad("min_range_m", std::to_string(o.min_range_m), "0 <= min_range_m < max_range_m");
}

StereoGeometry rectified_stereo_geometry(cv::Size image_size, const cv::Mat& q, const cv::Mat& p1) {
  if (q.rows != 4 || q.cols != 4 || p1.rows != 3 || p1.cols != 4 || q.channels() != 1 || p1.channels() != 1) {
    throw std::invalid_argument("rectified_stereo_geometry: expected Q 4x4 and P1 3x4");
  }
  StereoGeometry g;
  g.image_size = image_size;
  cv::Mat q64, p64;
  q.convertTo(q64, CV_64F);
  p1.convertTo(p64, CV_64F);
  g.q = cv::Matx44d(q64);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) g.p1(r, c) = p64.at<double>(r, c);
  return g;
}

StereoGeometry ideal_stereo_geometry(cv::Size image_size, double focal_px, double cx, double cy, double baseline_m) {
  StereoGeometry g;
  g.image_size = image_size;
  // cv::stereoRectify's Q for equal principal points: Tx = -baseline (right camera at +x).
  g.q = cv::Matx44d(1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, focal_px, 0, 0, 1.0 / baseline_m, 0);
  g.p1 << focal_px, 0, cx, 0, 0, focal_px, cy, 0, 0, 0, 1, 0;
  return g;
}

void reproject_disparity(const cv::Mat& disparity16, const cv::Matx44d& q, const StereoOptions& options,
                         PointCloud& cloud, long* valid) {
  if (disparity16.type() != CV_16SC1) throw std::invalid_argument("reproject_disparity: expected CV_16S disparity");
  cloud.points.clear();
  cloud.intensity.clear();
  const int stride = options.point_stride_px;
  const double rmin2 = options.min_range_m * options.min_range_m;
  const double rmax2 = options.max_range_m * options.max_range_m;
  const short invalid_below = static_cast<short>(options.min_disparity * 16);  // BM marks invalid as (min-1)*16
  cloud.points.reserve(static_cast<std::size_t>(disparity16.rows / stride + 1) *
                       static_cast<std::size_t>(disparity16.cols / stride + 1));
  long n_valid = 0;
  for (int v = 0; v < disparity16.rows; v += stride) {
    const short* row = disparity16.ptr<short>(v);
    const DisparityRow qrow(q, v);
    for (int u = 0; u < disparity16.cols; u += stride) {
      const short raw = row[u];
      if (raw <= invalid_below || raw <= 0) continue;
      ++n_valid;
      const double d = raw * (1.0 / 16.0);
      const double w = qrow.w(u, d);
      if (!(std::abs(w) > 1e-12)) continue;
      const double iw = 1.0 / w;
      const double x = qrow.x(u, d) * iw;
      const double y = qrow.y(u, d) * iw;
      const double z = qrow.z(u, d) * iw;
      const double r2 = x * x + y * y + z * z;
      if (r2 < rmin2 || r2 > rmax2 || z <= 0.0) continue;
      cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  if (valid) *valid = n_valid;
}

StereoCloud::StereoCloud(const StereoOptions& options, StereoGeometry geometry)
    : options_(options), geometry_(std::move(geometry)) {
  validate(options_);
  if (geometry_.image_size.width <= 0 || geometry_.image_size.height <= 0) {
    throw std::invalid_argument("stereo: calibration image size is empty");
  }
  if (options_.matcher == "bm") {
    auto bm = cv::StereoBM::create(options_.num_disparities, options_.block_size_px);
    bm->setMinDisparity(options_.min_disparity);
    bm->setUniquenessRatio(options_.uniqueness_ratio);
    bm->setTextureThreshold(options_.texture_threshold);
    bm->setPreFilterCap(options_.pre_filter_cap);
    bm->setSpeckleWindowSize(0);  // filtered in compute(), in px (see StereoOptions::speckle_range_px)
    matcher_ = bm;
  } else {
    const int b = options_.block_size_px;
    auto sg = cv::StereoSGBM::create(options_.min_disparity, options_.num_disparities, b, 8 * b * b, 32 * b * b, 1,
                                     options_.pre_filter_cap, options_.uniqueness_ratio,
                                     0, 0,  // speckles: filtered in compute()
                                     options_.matcher == "sgbm_3way" ? cv::StereoSGBM::MODE_SGBM_3WAY
                                                                     : cv::StereoSGBM::MODE_SGBM);
    matcher_ = sg;
  }
}

cv::Mat StereoCloud::rectify_left(const cv::Mat& left) const {
  if (geometry_.left_map_x.empty()) return left;
  cv::Mat out;
  cv::remap(left, out, geometry_.left_map_x, geometry_.left_map_y, cv::INTER_LINEAR);
  return out;
}

StereoCloudResult StereoCloud::compute(const cv::Mat& left, const cv::Mat& right) const {
  if (left.empty() || right.empty()) throw std::invalid_argument("stereo: empty left or right image");
  if (left.size() != right.size()) {
    throw std::invalid_argument("stereo: left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                                " but right image is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  }
  if (left.size() != geometry_.image_size) {
    throw std::invalid_argument("stereo: images are " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                                " but the calibration is for " + std::to_string(geometry_.image_size.width) + "x" +
                                std::to_string(geometry_.image_size.height));
  }
  StereoCloudResult r;
  auto t0 = std::chrono::steady_clock::now();
  cv::Mat gl = to_grey(left), gr = to_grey(right);
  if (!geometry_.left_map_x.empty()) {
    cv::Mat rl, rr;
    cv::remap(gl, rl, geometry_.left_map_x, geometry_.left_map_y, cv::INTER_LINEAR);
    cv::remap(gr, rr, geometry_.right_map_x, geometry_.right_map_y, cv::INTER_LINEAR);
    gl = rl;
    gr = rr;
  }
  r.rectify_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  matcher_->compute(gl, gr, r.disparity);
  if (options_.speckle_window_size_px > 0) {
    // What the matchers do internally, with the range in the disparity's fixed point (1/16 px).
    const int invalid = (options_.min_disparity - 1) * cv::StereoMatcher::DISP_SCALE;
    const auto max_diff = static_cast<int>(std::lround(options_.speckle_range_px * cv::StereoMatcher::DISP_SCALE));
    cv::filterSpeckles(r.disparity, invalid, options_.speckle_window_size_px, max_diff, speckle_buffer_);
  }
  r.match_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  reproject_disparity(r.disparity, geometry_.q, options_, r.cloud, &r.valid_disparities);
  r.reproject_ms = ms_since(t0);
  return r;
}

}  // namespace tidewatch::surface
