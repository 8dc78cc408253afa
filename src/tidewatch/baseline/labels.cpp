#include "tidewatch/baseline/labels.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace tidewatch::baseline {

MaskKind parse_mask_kind(const std::string& name) {
  if (name == "suim") return MaskKind::kSuim;
  if (name == "binary") return MaskKind::kBinary;
  throw std::invalid_argument("mask kind '" + name + "': expected suim or binary");
}

const char* to_string(MaskKind kind) { return kind == MaskKind::kSuim ? "suim" : "binary"; }

int suim_class(unsigned char r, unsigned char g, unsigned char b) {
  return (r >= 128 ? 4 : 0) | (g >= 128 ? 2 : 0) | (b >= 128 ? 1 : 0);
}

const char* suim_class_name(int code) {
  static constexpr const char* kNames[] = {"BW", "HD", "PF", "WR", "RO", "RI", "FV", "SR"};
  return code >= 0 && code < 8 ? kNames[code] : "?";
}

cv::Mat free_mask_from_suim(const cv::Mat& bgr_mask) {
  if (bgr_mask.empty() || bgr_mask.type() != CV_8UC3) {
    throw std::invalid_argument("SUIM mask: expected a non-empty 8-bit 3-channel colour image");
  }
  cv::Mat out(bgr_mask.size(), CV_8U);
  for (int y = 0; y < bgr_mask.rows; ++y) {
    const cv::Vec3b* in = bgr_mask.ptr<cv::Vec3b>(y);
    unsigned char* o = out.ptr<unsigned char>(y);
    for (int x = 0; x < bgr_mask.cols; ++x) o[x] = suim_class(in[x][2], in[x][1], in[x][0]) == 0 ? 255 : 0;
  }
  return out;
}

cv::Mat free_mask_from_binary(const cv::Mat& mask) {
  if (mask.empty() || mask.depth() != CV_8U || (mask.channels() != 1 && mask.channels() != 3)) {
    throw std::invalid_argument("binary mask: expected a non-empty 8-bit 1- or 3-channel image");
  }
  cv::Mat grey = mask;
  if (mask.channels() == 3) cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  cv::threshold(grey, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

cv::Mat free_mask_from(const cv::Mat& mask, MaskKind kind) {
  return kind == MaskKind::kSuim ? free_mask_from_suim(mask) : free_mask_from_binary(mask);
}

}  // namespace tidewatch::baseline
