#include "output_files.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

#include "cli.hpp"

namespace tidewatch::cli {
namespace fs = std::filesystem;

namespace {
std::string partial_name(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + ".partial" + p.extension().string())).string();
}
}  // namespace

PartialTextFile::PartialTextFile(const std::string& path) : path_(path), partial_(partial_name(path)) {
  out_.open(partial_);
  if (!out_) throw UserError(kExitOutput, partial_ + ": cannot open for writing");
}

PartialTextFile::~PartialTextFile() = default;

void PartialTextFile::write_line(const std::string& line) {
  out_ << line << '\n';
  out_.flush();
  if (!out_) throw UserError(kExitOutput, partial_ + ": write failed");
}

void PartialTextFile::commit() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) throw UserError(kExitOutput, path_ + ": cannot finalise: " + ec.message());
  committed_ = true;
}

PartialVideo::~PartialVideo() = default;

void PartialVideo::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) {
    partial_ = partial_name(path_);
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
}

void PartialVideo::commit() {
  if (!writer_.isOpened()) return;
  writer_.release();
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) throw UserError(kExitOutput, path_ + ": cannot finalise: " + ec.message());
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw UserError(kExitOutput, tmp + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw UserError(kExitOutput, path + ": cannot write: " + ec.message());
}

}  // namespace tidewatch::cli
