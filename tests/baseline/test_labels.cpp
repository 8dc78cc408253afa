// SUIM class-mask decoding and binary masks on hand-made pixels.
#include <gtest/gtest.h>

#include "tidewatch/baseline/labels.hpp"

namespace tidewatch::baseline {
namespace {

TEST(SuimMask, EveryClassColourDecodesAndOnlyBwIsFree) {
  // (R, G, B) of each class as published: 000 BW, 001 HD, 010 PF, 011 WR, 100 RO, 101 RI, 110 FV, 111 SR.
  const char* names[] = {"BW", "HD", "PF", "WR", "RO", "RI", "FV", "SR"};
  cv::Mat mask(3, 8, CV_8UC3);
  for (int code = 0; code < 8; ++code) {
    const unsigned char r = (code & 4) ? 255 : 0, g = (code & 2) ? 255 : 0, b = (code & 1) ? 255 : 0;
    EXPECT_EQ(suim_class(r, g, b), code);
    EXPECT_STREQ(suim_class_name(code), names[code]);
    mask.at<cv::Vec3b>(0, code) = cv::Vec3b(b, g, r);  // OpenCV order is BGR
    // JPEG-like noise around the pure colours, on the right side of 128.
    const unsigned char hi = 200, lo = 40;
    mask.at<cv::Vec3b>(1, code) = cv::Vec3b((code & 1) ? hi : lo, (code & 2) ? hi : lo, (code & 4) ? hi : lo);
    // Threshold edges: 128 is set, 127 is not.
    mask.at<cv::Vec3b>(2, code) = cv::Vec3b((code & 1) ? 128 : 127, (code & 2) ? 128 : 127, (code & 4) ? 128 : 127);
  }
  const cv::Mat free = free_mask_from_suim(mask);
  ASSERT_EQ(free.type(), CV_8U);
  for (int row = 0; row < 3; ++row) {
    for (int code = 0; code < 8; ++code) {
      EXPECT_EQ(free.at<unsigned char>(row, code), code == 0 ? 255 : 0) << "row " << row << " class " << names[code];
    }
  }
  EXPECT_STREQ(suim_class_name(8), "?");
}

TEST(SuimMask, ChannelOrderMatters) {
  // Pure blue in BGR (255, 0, 0) is class 001 (HD, divers), pure red (0, 0, 255) is 100 (RO, robots).
  cv::Mat m(1, 2, CV_8UC3);
  m.at<cv::Vec3b>(0, 0) = {255, 0, 0};
  m.at<cv::Vec3b>(0, 1) = {0, 0, 255};
  EXPECT_EQ(suim_class(m.at<cv::Vec3b>(0, 0)[2], m.at<cv::Vec3b>(0, 0)[1], m.at<cv::Vec3b>(0, 0)[0]), 1);
  EXPECT_EQ(suim_class(m.at<cv::Vec3b>(0, 1)[2], m.at<cv::Vec3b>(0, 1)[1], m.at<cv::Vec3b>(0, 1)[0]), 4);
  const cv::Mat free = free_mask_from_suim(m);
  EXPECT_EQ(free.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(free.at<unsigned char>(0, 1), 0);
}

TEST(BinaryMask, ThresholdAt128GreyOrColour) {
  cv::Mat grey = (cv::Mat_<unsigned char>(1, 4) << 0, 127, 128, 255);
  cv::Mat f = free_mask_from(grey, MaskKind::kBinary);
  EXPECT_EQ(f.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(f.at<unsigned char>(0, 1), 0);
  EXPECT_EQ(f.at<unsigned char>(0, 2), 255);
  EXPECT_EQ(f.at<unsigned char>(0, 3), 255);
  cv::Mat colour(1, 2, CV_8UC3);
  colour.at<cv::Vec3b>(0, 0) = {255, 255, 255};
  colour.at<cv::Vec3b>(0, 1) = {0, 0, 0};
  f = free_mask_from(colour, MaskKind::kBinary);
  EXPECT_EQ(f.at<unsigned char>(0, 0), 255);
  EXPECT_EQ(f.at<unsigned char>(0, 1), 0);
}

TEST(MaskKind, ParseAndErrors) {
  EXPECT_EQ(parse_mask_kind("suim"), MaskKind::kSuim);
  EXPECT_EQ(parse_mask_kind("binary"), MaskKind::kBinary);
  try {
    parse_mask_kind("bw");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'bw'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(free_mask_from_suim(cv::Mat(2, 2, CV_8U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(free_mask_from_binary(cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace tidewatch::baseline
