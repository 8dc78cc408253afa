#include "tidewatch/baseline/superpixels.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/slic.hpp>

#include <stdexcept>
#include <string>

namespace tidewatch::baseline {
namespace {

int slic_algorithm(const std::string& name) {
  if (name == "SLIC") return cv::ximgproc::SLIC;
  if (name == "SLICO") return cv::ximgproc::SLICO;
  if (name == "MSLIC") return cv::ximgproc::MSLIC;
  throw std::invalid_argument("slic.algorithm = '" + name + "': expected SLIC, SLICO or MSLIC");
}

void check_label_range(const Superpixels& sp, const char* what) {
  if (sp.labels.type() != CV_32S || sp.labels.empty()) {
    throw std::invalid_argument(std::string(what) + ": superpixel labels must be a non-empty CV_32S image");
  }
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(sp.labels, &lo, &hi);
  if (lo < 0.0 || hi >= sp.count) {
    throw std::invalid_argument(std::string(what) + ": labels in [" + std::to_string(static_cast<int>(lo)) + ", " +
                                std::to_string(static_cast<int>(hi)) + "], expected [0, " + std::to_string(sp.count) +
                                ")");
  }
}

void check_labels(const Superpixels& sp, const cv::Mat& other, const char* what) {
  check_label_range(sp, what);
  if (other.size() != sp.labels.size()) {
    throw std::invalid_argument(std::string(what) + ": image is " + std::to_string(other.cols) + "x" +
                                std::to_string(other.rows) + ", labels are " + std::to_string(sp.labels.cols) +
                                "x" + std::to_string(sp.labels.rows));
  }
}

}  // namespace

cv::Mat to_lab8(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("to_lab8: expected a non-empty 8-bit 3-channel BGR image");
  }
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  return lab;
}

Superpixels segment_superpixels(const cv::Mat& lab8, const SlicOptions& options) {
  if (lab8.empty() || lab8.type() != CV_8UC3) {
    throw std::invalid_argument("segment_superpixels: expected a non-empty 8-bit 3-channel Lab image");
  }
  const int algorithm = slic_algorithm(options.algorithm);
  if (options.region_size_px < 2 || lab8.cols < 2 * options.region_size_px || lab8.rows < 2 * options.region_size_px) {
    throw std::invalid_argument("segment_superpixels: region_size_px = " + std::to_string(options.region_size_px) +
                                " for a " + std::to_string(lab8.cols) + "x" + std::to_string(lab8.rows) +
                                " image; expected at least 2 and at most half of each side");
  }
  auto slic = cv::ximgproc::createSuperpixelSLIC(lab8, algorithm, options.region_size_px,
                                                 static_cast<float>(options.ruler));
  slic->iterate(options.iterations);
  if (options.min_element_size_percent > 0) slic->enforceLabelConnectivity(options.min_element_size_percent);
  cv::Mat raw;
  slic->getLabels(raw);

  // Renumber to 0..count-1: OpenCV's labels are not guaranteed contiguous after the connectivity step.
  double max_label = 0.0;
  cv::minMaxLoc(raw, nullptr, &max_label);
  std::vector<int> map(static_cast<std::size_t>(max_label) + 1, -1);
  for (int y = 0; y < raw.rows; ++y) {
    const int* row = raw.ptr<int>(y);
    for (int x = 0; x < raw.cols; ++x) map[static_cast<std::size_t>(row[x])] = 0;
  }
  int count = 0;
  for (int& m : map) {
    if (m == 0) m = count++;
  }
  Superpixels sp;
  sp.count = count;
  sp.labels.create(raw.size(), CV_32S);
  for (int y = 0; y < raw.rows; ++y) {
    const int* in = raw.ptr<int>(y);
    int* out = sp.labels.ptr<int>(y);
    for (int x = 0; x < raw.cols; ++x) out[x] = map[static_cast<std::size_t>(in[x])];
  }
  return sp;
}

std::vector<cv::Vec3d> superpixel_features(const Superpixels& sp, const cv::Mat& lab8, double lightness_weight) {
  check_labels(sp, lab8, "superpixel_features");
  if (lab8.type() != CV_8UC3) throw std::invalid_argument("superpixel_features: expected an 8-bit Lab image");
  std::vector<cv::Vec3d> sum(static_cast<std::size_t>(sp.count), cv::Vec3d(0, 0, 0));
  std::vector<long> n(static_cast<std::size_t>(sp.count), 0);
  for (int y = 0; y < lab8.rows; ++y) {
    const int* lab_row = sp.labels.ptr<int>(y);
    const cv::Vec3b* px = lab8.ptr<cv::Vec3b>(y);
    for (int x = 0; x < lab8.cols; ++x) {
      const auto k = static_cast<std::size_t>(lab_row[x]);
      sum[k][0] += px[x][0];
      sum[k][1] += px[x][1];
      sum[k][2] += px[x][2];
      ++n[k];
    }
  }
  // 8-bit Lab -> CIE Lab is affine, so the mean converts exactly: L = L8 * 100/255, a = a8 - 128, b = b8 - 128.
  std::vector<cv::Vec3d> mean(sum.size(), cv::Vec3d(0, 0, 0));
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (n[k] == 0) continue;
    const double inv = 1.0 / static_cast<double>(n[k]);
    mean[k] = cv::Vec3d(lightness_weight * sum[k][0] * inv * (100.0 / 255.0), sum[k][1] * inv - 128.0,
                        sum[k][2] * inv - 128.0);
  }
  return mean;
}

std::vector<int> superpixel_sizes(const Superpixels& sp) {
  check_label_range(sp, "superpixel_sizes");
  std::vector<int> n(static_cast<std::size_t>(sp.count), 0);
  for (int y = 0; y < sp.labels.rows; ++y) {
    const int* row = sp.labels.ptr<int>(y);
    for (int x = 0; x < sp.labels.cols; ++x) ++n[static_cast<std::size_t>(row[x])];
  }
  return n;
}

std::vector<double> superpixel_free_share(const Superpixels& sp, const cv::Mat& free_mask) {
  check_labels(sp, free_mask, "superpixel_free_share");
  if (free_mask.type() != CV_8U) throw std::invalid_argument("superpixel_free_share: expected a CV_8U mask");
  std::vector<long> free(static_cast<std::size_t>(sp.count), 0);
  std::vector<long> n(static_cast<std::size_t>(sp.count), 0);
  for (int y = 0; y < free_mask.rows; ++y) {
    const int* row = sp.labels.ptr<int>(y);
    const unsigned char* m = free_mask.ptr<unsigned char>(y);
    for (int x = 0; x < free_mask.cols; ++x) {
      const auto k = static_cast<std::size_t>(row[x]);
      ++n[k];
      if (m[x] >= 128) ++free[k];
    }
  }
  std::vector<double> share(n.size(), 0.0);
  for (std::size_t k = 0; k < n.size(); ++k) {
    if (n[k] > 0) share[k] = static_cast<double>(free[k]) / static_cast<double>(n[k]);
  }
  return share;
}

cv::Mat paint_superpixels(const Superpixels& sp, const std::vector<unsigned char>& flags) {
  if (flags.size() != static_cast<std::size_t>(sp.count)) {
    throw std::invalid_argument("paint_superpixels: " + std::to_string(flags.size()) + " flags for " +
                                std::to_string(sp.count) + " superpixels");
  }
  check_label_range(sp, "paint_superpixels");
  cv::Mat mask(sp.labels.size(), CV_8U);
  for (int y = 0; y < sp.labels.rows; ++y) {
    const int* row = sp.labels.ptr<int>(y);
    unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < sp.labels.cols; ++x) m[x] = flags[static_cast<std::size_t>(row[x])] ? 255 : 0;
  }
  return mask;
}

}  // namespace tidewatch::baseline
