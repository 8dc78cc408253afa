#pragma once
// The output files of a run. Every file is written as `name.partial.ext` and renamed only after every
// write, the flush and the close succeeded (a video is also read back and its frames counted), so a run
// that dies, is killed or runs out of disk leaves nothing that passes for a finished output. A failed
// write throws UserError(kExitOutput) naming the file.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>
#include <string>

namespace tidewatch::cli {

/// Makes `dir` the output directory of this run. A missing or empty directory is created and marked as
/// a run's (a file `.tidewatch-run`). A non-empty one is refused unless `overwrite`; with `overwrite`
/// it must carry the mark of an earlier run, and everything in it is removed first, so files of two runs
/// never stand side by side. Throws UserError(kExitOutput).
void prepare_output_dir(const std::string& dir, bool overwrite);

/// A folder inside an output directory (created; must not exist yet as a file).
std::string make_output_subdir(const std::string& dir, const std::string& name);

/// `name.partial.ext` for `name.ext`.
std::string partial_path(const std::string& path);

class PartialTextFile {
 public:
  explicit PartialTextFile(const std::string& path);
  ~PartialTextFile();
  PartialTextFile(const PartialTextFile&) = delete;
  PartialTextFile& operator=(const PartialTextFile&) = delete;
  std::ostream& stream() { return out_; }
  void write_line(const std::string& line);
  /// Flushes and closes; throws if any write failed. A run with several outputs finishes them all before
  /// it commits any, so a failure leaves none of them under its final name.
  void finish();
  void commit();  ///< finish() if not done, then rename to the final name
  const std::string& path() const { return path_; }

 private:
  void check(const char* what);
  std::string path_, partial_;
  std::ofstream out_;
  bool finished_ = false;
  bool committed_ = false;
};

/// mp4 video (mp4v) written as `name.partial.mp4`, renamed on commit after it was read back with as
/// many frames as were written. Opens on the first frame; a video without frames is not written.
class PartialVideo {
 public:
  PartialVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}
  ~PartialVideo();
  PartialVideo(const PartialVideo&) = delete;
  PartialVideo& operator=(const PartialVideo&) = delete;
  void write(const cv::Mat& frame);
  /// Closes the file and reads it back; throws unless every frame written can be read.
  void finish();
  void commit();  ///< finish() if not done, then rename to the final name
  bool opened() const { return writer_.isOpened(); }
  long frames() const { return frames_; }

 private:
  std::string path_;
  std::string partial_;
  double fps_;
  cv::VideoWriter writer_;
  cv::Size size_;
  long frames_ = 0;
  bool finished_ = false;
  bool committed_ = false;
};

/// Writes `text` to `path` through a partial file; throws UserError(kExitOutput) naming the file.
void write_file_atomic(const std::string& path, const std::string& text);
/// Writes an image (format by the extension) to `path` through a partial file; throws the same way.
void write_image_atomic(const std::string& path, const cv::Mat& image);

}  // namespace tidewatch::cli
