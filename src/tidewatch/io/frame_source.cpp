#include "tidewatch/io/frame_source.hpp"

#include <glob.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <filesystem>

#include "tidewatch/io/image_file.hpp"

namespace tidewatch::io {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

cv::Mat to_bgr8(const cv::Mat& m) {
  if (m.empty()) return m;
  cv::Mat out = m;
  if (out.depth() != CV_8U) {
    double lo, hi;
    cv::minMaxLoc(out.reshape(1), &lo, &hi);
    out.convertTo(out, CV_8U, hi > 255 ? 255.0 / 65535.0 : 1.0);
  }
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  if (out.channels() == 4) cv::cvtColor(out, out, cv::COLOR_BGRA2BGR);
  return out;
}

class ImageListSource : public FrameSource {
 public:
  ImageListSource(std::string name, std::vector<std::string> files, double rate)
      : name_(std::move(name)), files_(std::move(files)), rate_(rate) {}
  bool read(Frame& frame) override {
    while (next_ < files_.size()) {
      const std::string& path = files_[next_];
      const int index = static_cast<int>(next_++);
      std::string problem;
      cv::Mat img = to_bgr8(read_image_file(path, cv::IMREAD_UNCHANGED, problem));
      if (img.empty() || img.type() != CV_8UC3) {
        skip(problem.empty() ? path + ": cannot decode image" : problem);
        continue;
      }
      frame.index = index;
      frame.time_s = index / rate_;
      frame.bgr = img;
      frame.stem = fs::path(path).stem().string();
      return true;
    }
    return false;
  }
  long size_hint() const override { return static_cast<long>(files_.size()); }
  std::string name() const override { return name_; }
  bool is_image_set() const override { return true; }

 private:
  std::string name_;
  std::vector<std::string> files_;
  double rate_;
  std::size_t next_ = 0;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(std::string name, cv::VideoCapture cap, bool live, const FrameSourceOptions& o)
      : name_(std::move(name)), cap_(std::move(cap)), live_(live), options_(o) {
    count_ = live_ ? -1 : static_cast<long>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = o.nominal_rate_hz;
    start_ = std::chrono::steady_clock::now();
  }
  bool read(Frame& frame) override {
    int failures = 0;
    while (true) {
      cv::Mat img;
      const bool ok = cap_.read(img);
      const int index = next_++;
      if (ok && !img.empty()) {
        frame.index = index;
        frame.bgr = to_bgr8(img);
        frame.stem.clear();
        frame.time_s = live_ ? std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()
                             : index / fps_;
        return true;
      }
      // End of a file, or a frame that failed to decode mid-stream: skip it if frames remain.
      const bool more = live_ || (count_ > 0 && index < count_ - 1);
      if (!more || ++failures >= options_.max_consecutive_failures) {
        if (more) skip(name_ + ": stream stopped after " + std::to_string(failures) + " failed reads at frame " + std::to_string(index));
        return false;
      }
      skip(name_ + ": frame " + std::to_string(index) + " could not be decoded");
      if (!live_) cap_.set(cv::CAP_PROP_POS_FRAMES, index + 1);
    }
  }
  long size_hint() const override { return count_ > 0 ? count_ : -1; }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  cv::VideoCapture cap_;
  bool live_;
  FrameSourceOptions options_;
  long count_ = -1;
  double fps_ = 30;
  int next_ = 0;
  std::chrono::steady_clock::time_point start_;
};

bool is_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

}  // namespace

bool has_image_extension(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

std::vector<std::string> list_images(const std::string& dir_or_glob) {
  std::vector<std::string> files;
  if (is_glob(dir_or_glob)) {
    glob_t g{};
    if (::glob(dir_or_glob.c_str(), 0, nullptr, &g) == 0) {
      for (std::size_t i = 0; i < g.gl_pathc; ++i) {
        if (has_image_extension(g.gl_pathv[i]) && fs::is_regular_file(g.gl_pathv[i])) files.emplace_back(g.gl_pathv[i]);
      }
    }
    globfree(&g);
  } else {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_or_glob, ec)) {
      if (e.is_regular_file() && has_image_extension(e.path().string())) files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, const FrameSourceOptions& options) {
  if (spec.rfind("cam:", 0) == 0) {
    const std::string n = spec.substr(4);
    if (n.empty() || !std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw InputError(spec + ": expected cam:N with N a camera number (e.g. cam:0 for /dev/video0)");
    }
    cv::VideoCapture cap;
    if (!fs::exists("/dev/video" + n) || !cap.open(std::stoi(n), cv::CAP_V4L2) || !cap.isOpened()) {
      throw InputError(spec + ": cannot open camera /dev/video" + n);
    }
    return std::make_unique<VideoSource>(spec, std::move(cap), true, options);
  }
  std::error_code ec;
  if (is_glob(spec) || fs::is_directory(spec, ec)) {
    auto files = list_images(spec);
    if (files.empty()) {
      throw InputError(spec + (is_glob(spec) ? ": pattern matches no image files" : ": directory holds no image files") +
                       " (expected .jpg, .jpeg, .png, .bmp, .tif or .tiff)");
    }
    return std::make_unique<ImageListSource>(spec, std::move(files), options.nominal_rate_hz);
  }
  if (!fs::exists(spec, ec)) throw InputError(spec + ": no such file or directory");
  if (!fs::is_regular_file(spec, ec)) throw InputError(spec + ": not a regular file");
  if (has_image_extension(spec)) {
    std::string problem;
    if (read_image_file(spec, cv::IMREAD_UNCHANGED, problem).empty()) throw InputError(problem);
    return std::make_unique<ImageListSource>(spec, std::vector<std::string>{spec}, options.nominal_rate_hz);
  }
  cv::VideoCapture cap(spec, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw InputError(spec + ": cannot open as a video (and not an image file)");
  return std::make_unique<VideoSource>(spec, std::move(cap), false, options);
}

}  // namespace tidewatch::io
