// A JPEG cut short is refused instead of being decoded with grey rows; whole files of any format pass.
#include <gtest/gtest.h>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <vector>

#include "tidewatch/io/image_file.hpp"

namespace fs = std::filesystem;
namespace tio = tidewatch::io;

namespace {

std::string encode(const std::string& ext, const cv::Mat& img, const std::vector<int>& params = {}) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf, params));
  return std::string(buf.begin(), buf.end());
}

cv::Mat noise_image() {
  cv::Mat img(64, 80, CV_8UC3);
  cv::randu(img, 0, 255);
  return img;
}

}  // namespace

TEST(ImageFile, WholeJpegsPassEveryCutFails) {
  for (const bool progressive : {false, true}) {
    const std::string jpeg = encode(".jpg", noise_image(), {cv::IMWRITE_JPEG_PROGRESSIVE, progressive ? 1 : 0,
                                                            cv::IMWRITE_JPEG_RST_INTERVAL, 2});
    EXPECT_EQ(tio::incomplete_jpeg_reason(jpeg), "");
    EXPECT_EQ(tio::incomplete_jpeg_reason(jpeg + std::string(7, '\0')), "") << "bytes after EOI are allowed";
    // Every cut, from inside the header to just before the last byte, is detected.
    for (std::size_t cut = 2; cut < jpeg.size(); cut += (cut < 700 ? 1 : 37)) {
      ASSERT_NE(tio::incomplete_jpeg_reason(jpeg.substr(0, cut)), "") << "cut at " << cut << " of " << jpeg.size();
    }
    EXPECT_NE(tio::incomplete_jpeg_reason(jpeg.substr(0, jpeg.size() - 1)), "");
  }
}

TEST(ImageFile, OtherFormatsAndGarbageAreLeftToTheDecoder) {
  EXPECT_EQ(tio::incomplete_jpeg_reason(encode(".png", noise_image())), "");
  EXPECT_EQ(tio::incomplete_jpeg_reason(""), "");
  EXPECT_EQ(tio::incomplete_jpeg_reason("\xff"), "");
  EXPECT_NE(tio::incomplete_jpeg_reason(std::string("\xff\xd8\xff\xe0\x00\x01", 6)), "") << "length below 2";
}

TEST(ImageFile, ReadImageFileNamesTheFileAndTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_imgfile_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string jpeg = encode(".jpg", noise_image());
  const std::string whole = (dir / "whole.jpg").string(), cut = (dir / "cut.jpg").string();
  std::ofstream(whole, std::ios::binary) << jpeg;
  std::ofstream(cut, std::ios::binary) << jpeg.substr(0, jpeg.size() * 2 / 3);
  std::string problem;
  const cv::Mat img = tio::read_image_file(whole, cv::IMREAD_COLOR, problem);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(img.size(), cv::Size(80, 64));
  // The decoder alone accepts the cut file (this is what the check is for) ...
  EXPECT_FALSE(cv::imread(cut, cv::IMREAD_COLOR).empty());
  // ... read_image_file does not.
  EXPECT_TRUE(tio::read_image_file(cut, cv::IMREAD_COLOR, problem).empty());
  EXPECT_NE(problem.find(cut), std::string::npos) << problem;
  EXPECT_NE(problem.find("truncated"), std::string::npos) << problem;
  EXPECT_TRUE(tio::read_image_file((dir / "none.jpg").string(), cv::IMREAD_COLOR, problem).empty());
  EXPECT_NE(problem.find("none.jpg"), std::string::npos) << problem;
  fs::remove_all(dir);
}
