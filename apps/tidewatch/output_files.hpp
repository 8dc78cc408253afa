#pragma once
// Output files that are marked as partial while being written: `name.partial` until commit().
// A run that dies leaves only *.partial files, so nothing half-written passes for complete.
#include <opencv2/videoio.hpp>

#include <fstream>
#include <string>

namespace tidewatch::cli {

class PartialTextFile {
 public:
  explicit PartialTextFile(const std::string& path);
  ~PartialTextFile();
  std::ostream& stream() { return out_; }
  void write_line(const std::string& line);
  void commit();  ///< close and rename to the final name
  const std::string& path() const { return path_; }

 private:
  std::string path_, partial_;
  std::ofstream out_;
  bool committed_ = false;
};

/// mp4 video (mp4v) written as `annotated.partial.mp4`, renamed on commit. Opens on the first frame.
class PartialVideo {
 public:
  PartialVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}
  ~PartialVideo();
  void write(const cv::Mat& frame);
  void commit();
  bool opened() const { return writer_.isOpened(); }

 private:
  std::string path_;
  std::string partial_;
  double fps_;
  cv::VideoWriter writer_;
  cv::Size size_;
};

/// Writes `text` to `path` atomically (temporary file + rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace tidewatch::cli
