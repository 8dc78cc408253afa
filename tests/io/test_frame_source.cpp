#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "tidewatch/io/frame_source.hpp"

namespace tidewatch::io {
namespace {
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("tw_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

cv::Mat colour(int v) { return cv::Mat(48, 64, CV_8UC3, cv::Scalar(v, v / 2, 255 - v)); }

TEST(FrameSource, FolderIsSortedAndSkipsUndecodableFiles) {
  TempDir d;
  cv::imwrite(d / "b_002.png", colour(20));
  cv::imwrite(d / "a_001.png", colour(10));
  cv::imwrite(d / "c_003.jpg", colour(30));
  std::ofstream(d / "d_004.png") << "not a png";
  std::ofstream(d / "notes.txt") << "ignored";
  auto src = open_frame_source(d.str());
  EXPECT_EQ(src->size_hint(), 4);
  EXPECT_TRUE(src->is_image_set());
  Frame f;
  std::vector<std::string> stems;
  while (src->read(f)) {
    EXPECT_EQ(f.bgr.type(), CV_8UC3);
    stems.push_back(f.stem);
  }
  EXPECT_EQ(stems, (std::vector<std::string>{"a_001", "b_002", "c_003"}));
  EXPECT_EQ(src->skipped(), 1);
  ASSERT_EQ(src->problems().size(), 1u);
  EXPECT_NE(src->problems()[0].find("d_004.png"), std::string::npos);
}

TEST(FrameSource, GlobSelectsMatchingImages) {
  TempDir d;
  cv::imwrite(d / "x1.png", colour(1));
  cv::imwrite(d / "x2.png", colour(2));
  cv::imwrite(d / "y1.png", colour(3));
  auto src = open_frame_source(d / "x*.png");
  EXPECT_EQ(src->size_hint(), 2);
}

TEST(FrameSource, GreyAndSixteenBitImagesBecomeBgr8) {
  TempDir d;
  cv::imwrite(d / "g.png", cv::Mat(20, 30, CV_8UC1, cv::Scalar(100)));
  cv::imwrite(d / "w.png", cv::Mat(20, 30, CV_16UC1, cv::Scalar(40000)));
  auto src = open_frame_source(d.str());
  Frame f;
  while (src->read(f)) EXPECT_EQ(f.bgr.type(), CV_8UC3);
  EXPECT_EQ(src->skipped(), 0);
}

TEST(FrameSource, ClearErrorsForBadInputs) {
  TempDir d;
  const auto expect_error = [](const std::string& spec, const std::string& needle) {
    try {
      open_frame_source(spec);
      ADD_FAILURE() << "no error for " << spec;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(d / "missing.mp4", "no such file");
  expect_error(d.str(), "no image files");  // empty directory
  expect_error(d / "*.png", "matches no image");
  std::ofstream(d / "junk.mp4") << "definitely not a video";
  expect_error(d / "junk.mp4", "cannot open as a video");
  std::ofstream(d / "bad.jpg") << "xx";
  expect_error(d / "bad.jpg", "cannot decode");
  expect_error("cam:99", "cannot open camera");
  expect_error("cam:x", "expected cam:N");
}

TEST(FrameSource, VideoReadsAllFramesAndReportsATruncatedTail) {
  TempDir d;
  const std::string path = d / "clip.mkv";
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 20; ++i) w.write(colour(i * 10));
  }
  {
    auto src = open_frame_source(path);
    Frame f;
    int n = 0;
    while (src->read(f)) {
      EXPECT_EQ(f.index, n);
      EXPECT_NEAR(f.time_s, n / 10.0, 1e-6);
      ++n;
    }
    EXPECT_EQ(n, 20);
    EXPECT_EQ(src->skipped(), 0);
  }
  // Cut the file in half: the reader must stop cleanly, never hang or crash.
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  auto src = open_frame_source(path);
  Frame f;
  int n = 0;
  while (src->read(f)) ++n;
  EXPECT_LT(n, 20);
  EXPECT_EQ(n + src->skipped() > 0, true);
}

}  // namespace
}  // namespace tidewatch::io
