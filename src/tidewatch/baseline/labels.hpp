#pragma once
// Free-space labels for training and evaluation, from the two mask formats the project meets:
// SUIM colour-coded class masks (Islam et al., IROS 2020) and binary masks (255 = free) as written by
// `tidewatch sim underwater`.
#include <opencv2/core.hpp>

#include <string>

namespace tidewatch::baseline {

enum class MaskKind {
  kSuim,    ///< colour-coded SUIM classes; BW (background water, black) = free, every other class = obstacle
  kBinary,  ///< single channel (or grey-looking colour), >= 128 = free
};
/// "suim" or "binary"; throws std::invalid_argument naming the value otherwise.
MaskKind parse_mask_kind(const std::string& name);
const char* to_string(MaskKind kind);

/// SUIM class code (R, G, B bits after thresholding each channel at 128, R the most significant):
/// 0 BW, 1 HD, 2 PF, 3 WR, 4 RO, 5 RI, 6 FV, 7 SR.
int suim_class(unsigned char r, unsigned char g, unsigned char b);
/// Name of a SUIM class code ("BW", "HD", ...); "?" out of range.
const char* suim_class_name(int code);

/// CV_8UC3 BGR SUIM mask -> CV_8U free mask, 255 where the class is BW (all channels < 128).
cv::Mat free_mask_from_suim(const cv::Mat& bgr_mask);
/// CV_8U (or CV_8UC3, converted to grey) binary mask -> CV_8U free mask, 255 where the value is >= 128.
cv::Mat free_mask_from_binary(const cv::Mat& mask);
/// Dispatches on the kind; throws std::invalid_argument on an empty image or a wrong type.
cv::Mat free_mask_from(const cv::Mat& mask, MaskKind kind);

}  // namespace tidewatch::baseline
