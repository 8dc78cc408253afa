#pragma once
// SLIC superpixels on CIE Lab (OpenCV contrib ximgproc) and the per-superpixel statistics the baseline
// classifies: mean Lab colour and, for training, the share of free pixels under a mask.
#include <opencv2/core.hpp>

#include <vector>

#include "tidewatch/baseline/config.hpp"

namespace tidewatch::baseline {

/// BGR 8-bit -> OpenCV's 8-bit Lab (L * 255/100, a + 128, b + 128). Throws std::invalid_argument if the
/// image is empty or not CV_8UC3.
cv::Mat to_lab8(const cv::Mat& bgr);

/// A superpixel segmentation: labels 0..count-1, every label used at least once.
struct Superpixels {
  cv::Mat labels;  ///< CV_32S, the size of the segmented image
  int count = 0;   ///< number of superpixels
};

/// Runs SLIC (createSuperpixelSLIC, iterate, enforceLabelConnectivity) on an 8-bit Lab image and renumbers
/// the labels to 0..count-1 in increasing order of OpenCV's label. Throws std::invalid_argument on an empty
/// or non-CV_8UC3 image, an unknown algorithm, or an image smaller than two superpixels across.
Superpixels segment_superpixels(const cv::Mat& lab8, const SlicOptions& options);

/// Mean feature (w_L L, a, b) per superpixel, in CIE Lab units (L in [0, 100], a, b in [-128, 127]),
/// from an 8-bit Lab image of the labels' size. A superpixel without pixels gets (0, 0, 0).
std::vector<cv::Vec3d> superpixel_features(const Superpixels& sp, const cv::Mat& lab8, double lightness_weight);

/// Number of pixels per superpixel.
std::vector<int> superpixel_sizes(const Superpixels& sp);

/// Share in [0, 1] of each superpixel's pixels that are free (mask value >= 128). `free_mask` is CV_8U of
/// the labels' size.
std::vector<double> superpixel_free_share(const Superpixels& sp, const cv::Mat& free_mask);

/// Paints a per-superpixel flag into a CV_8U mask: 255 where the pixel's superpixel is flagged.
cv::Mat paint_superpixels(const Superpixels& sp, const std::vector<unsigned char>& flags);

}  // namespace tidewatch::baseline
