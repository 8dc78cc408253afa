#include "output_files.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

#include "cli.hpp"

namespace tidewatch::cli {
namespace fs = std::filesystem;

namespace {

constexpr const char* kRunMark = ".tidewatch-run";

void finalise(const std::string& partial, const std::string& path) {
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw UserError(kExitOutput, path + ": cannot finalise: " + ec.message());
}

void mark_run(const fs::path& dir) {
  std::ofstream mark(dir / kRunMark);
  mark << "an output directory of tidewatch; --overwrite may replace everything in it\n";
  mark.close();
  if (!mark) throw UserError(kExitOutput, (dir / kRunMark).string() + ": cannot write");
}

void clear_earlier_run(const fs::path& dir) {
  if (!fs::exists(dir / kRunMark)) {
    throw UserError(kExitOutput, dir.string() +
                                     ": not empty and not the output of an earlier tidewatch run (no " + kRunMark +
                                     "); --overwrite replaces only such a directory: remove it or choose another");
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::error_code ec;
    fs::remove_all(entry.path(), ec);
    if (ec) throw UserError(kExitOutput, entry.path().string() + ": cannot remove the earlier run's output: " + ec.message());
  }
}

}  // namespace

void prepare_output_dir(const std::string& dir, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw UserError(kExitOutput, dir + ": exists and is not a directory");
    if (!fs::is_empty(dir, ec)) {
      if (!overwrite) throw UserError(kExitOutput, dir + ": output directory is not empty (pass --overwrite to replace it)");
      clear_earlier_run(dir);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw UserError(kExitOutput, dir + ": cannot create output directory: " + ec.message());
  mark_run(dir);
}

std::string make_output_subdir(const std::string& dir, const std::string& name) {
  const fs::path sub = fs::path(dir) / name;
  std::error_code ec;
  fs::create_directories(sub, ec);
  if (ec || !fs::is_directory(sub)) throw UserError(kExitOutput, sub.string() + ": cannot create: " + ec.message());
  return sub.string();
}

std::string partial_path(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + ".partial" + p.extension().string())).string();
}

PartialTextFile::PartialTextFile(const std::string& path) : path_(path), partial_(partial_path(path)) {
  out_.open(partial_);
  if (!out_) throw UserError(kExitOutput, partial_ + ": cannot open for writing");
}

PartialTextFile::~PartialTextFile() = default;

void PartialTextFile::check(const char* what) {
  if (!out_) throw UserError(kExitOutput, partial_ + ": " + what + " failed (disk full?); the file is incomplete");
}

void PartialTextFile::write_line(const std::string& line) {
  out_ << line << '\n';
  out_.flush();
  check("write");
}

void PartialTextFile::finish() {
  if (finished_) return;
  out_.flush();
  check("write");
  out_.close();
  check("close");
  finished_ = true;
}

void PartialTextFile::commit() {
  if (committed_) return;
  finish();
  finalise(partial_, path_);
  committed_ = true;
}

PartialVideo::~PartialVideo() = default;

void PartialVideo::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) {
    partial_ = partial_path(path_);
    size_ = frame.size();
    writer_.open(partial_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_ > 0 ? fps_ : 30.0, size_, true);
    if (!writer_.isOpened()) throw UserError(kExitOutput, partial_ + ": cannot open video writer (mp4v)");
  }
  if (frame.size() == size_) {
    writer_.write(frame);
  } else {
    cv::Mat resized;
    cv::resize(frame, resized, size_);
    writer_.write(resized);
  }
  ++frames_;
}

void PartialVideo::finish() {
  if (finished_ || !writer_.isOpened()) return;
  writer_.release();
  // The writer reports no errors: read the file back and count its frames.
  cv::VideoCapture check(partial_, cv::CAP_FFMPEG);
  const long readable = check.isOpened() ? static_cast<long>(check.get(cv::CAP_PROP_FRAME_COUNT)) : 0;
  if (readable != frames_) {
    throw UserError(kExitOutput, partial_ + ": " + std::to_string(readable) + " of the " + std::to_string(frames_) +
                                     " frames written can be read back (disk full?); the video is incomplete");
  }
  finished_ = true;
}

void PartialVideo::commit() {
  if (frames_ == 0 || committed_) return;
  finish();
  finalise(partial_, path_);
  committed_ = true;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string partial = partial_path(path);
  std::ofstream out(partial);
  out << text;
  out.flush();
  out.close();
  if (!out) throw UserError(kExitOutput, partial + ": write failed (disk full?); the file is incomplete");
  finalise(partial, path);
}

void write_image_atomic(const std::string& path, const cv::Mat& image) {
  const std::string partial = partial_path(path);
  bool ok = false;
  try {
    ok = cv::imwrite(partial, image);
  } catch (const cv::Exception& e) {
    throw UserError(kExitOutput, partial + ": cannot write image: " + e.what());
  }
  std::error_code ec;
  if (!ok || fs::file_size(partial, ec) == 0 || ec) {
    throw UserError(kExitOutput, partial + ": cannot write image (disk full?)");
  }
  finalise(partial, path);
}

}  // namespace tidewatch::cli
