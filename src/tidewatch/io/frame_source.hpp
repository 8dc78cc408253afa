#pragma once
// Frame sources for the monocular pipeline: a video file, one image, a folder or glob of images
// (sorted by name), or a V4L2 camera (`cam:N`). The synthetic stream lives in sim/ and implements
// the same interface.
#include <opencv2/core.hpp>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tidewatch::io {

/// The input cannot be opened or is not what was expected; the message names it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  int index = 0;       ///< 0-based position in the stream (skipped frames keep their index)
  double time_s = 0;   ///< timestamp from the container, or index / nominal rate
  cv::Mat bgr;         ///< CV_8UC3
  std::string stem;    ///< file stem for image inputs, empty for streams
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Next frame; false at the end of the stream. Frames that fail to decode are skipped and counted.
  virtual bool read(Frame& frame) = 0;
  /// Number of frames if known, else -1.
  virtual long size_hint() const { return -1; }
  /// What is being read, for messages.
  virtual std::string name() const = 0;
  /// True for inputs made of separate image files (outputs are then named after each file's stem).
  virtual bool is_image_set() const { return false; }
  int skipped() const { return skipped_; }
  /// One line per skipped frame: which and why.
  const std::vector<std::string>& problems() const { return problems_; }

 protected:
  void skip(const std::string& why) {
    ++skipped_;
    if (problems_.size() < 100) problems_.push_back(why);
  }

 private:
  int skipped_ = 0;
  std::vector<std::string> problems_;
};

struct FrameSourceOptions {
  double nominal_rate_hz = 30.0;  ///< timestamps of image sets (and videos without timestamps)
  int max_consecutive_failures = 25;  ///< a video that fails this many times in a row has ended
};

/// Opens `spec`: "cam:N", a directory, a glob pattern (with * ? or [), an image file, or a video file.
/// Throws InputError naming the input when it cannot be opened or holds no images.
std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, const FrameSourceOptions& options = {});

/// Sorted image files of a directory or glob (jpg, jpeg, png, bmp, tif, tiff; case-insensitive).
std::vector<std::string> list_images(const std::string& dir_or_glob);

bool has_image_extension(const std::string& path);

}  // namespace tidewatch::io
