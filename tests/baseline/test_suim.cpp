// The baseline on real SUIM photographs (../shared/data/suim-test): trained on half of the 8 images, tested
// on the other half. Skipped with a message when the data is absent. TIDEWATCH_SUIM_DIR overrides the
// location (e.g. from a git worktree, where ../shared is not the shared data directory).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/labels.hpp"
#include "tidewatch/baseline/training.hpp"

namespace tidewatch::baseline {
namespace {

namespace fs = std::filesystem;
fs::path suim_dir() {
  const char* env = std::getenv("TIDEWATCH_SUIM_DIR");
  return env != nullptr && *env != '\0' ? fs::path(env) : fs::path(TIDEWATCH_SOURCE_DIR "/../shared/data/suim-test");
}
const fs::path kSuimDir = suim_dir();

struct Labelled {
  std::string name;
  cv::Mat bgr;
  cv::Mat free_mask;  // BW pixels = 255, image size
};

std::vector<Labelled> load_suim() {
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(kSuimDir / "images")) {
    if (e.path().extension() == ".jpg") images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  std::vector<Labelled> out;
  for (const auto& p : images) {
    const fs::path mask_path = kSuimDir / "masks" / (p.stem().string() + ".bmp");
    Labelled l{p.stem().string(), cv::imread(p.string(), cv::IMREAD_COLOR), {}};
    const cv::Mat mask = cv::imread(mask_path.string(), cv::IMREAD_COLOR);
    if (l.bgr.empty() || mask.empty()) continue;
    cv::Mat resized;
    cv::resize(mask, resized, l.bgr.size(), 0, 0, cv::INTER_NEAREST);
    l.free_mask = free_mask_from_suim(resized);
    out.push_back(l);
  }
  return out;
}

// Independent of the library: every pixel of the circle (inside the image) is BW.
bool circle_in_bw(const cv::Mat& bw, cv::Point2d c, double r) {
  for (int y = 0; y < bw.rows; ++y) {
    for (int x = 0; x < bw.cols; ++x) {
      if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) <= r * r && bw.at<unsigned char>(y, x) == 0) return false;
    }
  }
  return true;
}

struct FoldResult {
  int images = 0;
  int safe = 0;       // escape found and its circle lies in BW pixels
  int no_escape = 0;  // upward fallback
  double pixel_balanced_accuracy = 0.0;  // of the free mask against BW, mean over images
};

// Runs the detector on `data[i]` for every i with i % 2 == parity and scores it against the BW pixels.
FoldResult evaluate(const SuperpixelDetector& detector, const std::vector<Labelled>& data, int parity) {
  FoldResult fold;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (static_cast<int>(i % 2) != parity) continue;
    const SuperpixelFrameResult r = detector.process(data[i].bgr);
    cv::Mat bw;
    cv::resize(data[i].free_mask, bw, r.frame.size, 0, 0, cv::INTER_NEAREST);
    long tp = 0, fn = 0, tn = 0, fp = 0;
    for (int y = 0; y < bw.rows; ++y) {
      for (int x = 0; x < bw.cols; ++x) {
        const bool truth = bw.at<unsigned char>(y, x) != 0;
        const bool said = r.frame.free_mask.at<unsigned char>(y, x) != 0;
        (truth ? (said ? tp : fn) : (said ? fp : tn)) += 1;
      }
    }
    const double tpr = tp + fn ? static_cast<double>(tp) / (tp + fn) : 1.0;
    const double tnr = tn + fp ? static_cast<double>(tn) / (tn + fp) : 1.0;
    const bool safe = r.frame.escape_found && circle_in_bw(bw, r.frame.escape_px, r.frame.radius_px);
    std::printf("  %-10s BW %5.1f%%  said free %5.1f%%  pixel BA %.3f  escape %s (%3.0f, %3.0f)  %-6s  %.0f ms\n",
                data[i].name.c_str(), 100.0 * (tp + fn) / bw.total(), 100.0 * (tp + fp) / bw.total(),
                0.5 * (tpr + tnr), r.frame.escape_found ? "found" : "none ", r.frame.escape_px.x, r.frame.escape_px.y,
                safe ? "SAFE" : (r.frame.escape_found ? "UNSAFE" : "upward"), r.frame.total_ms());
    EXPECT_TRUE(std::isfinite(r.frame.escape_px.x) && std::isfinite(r.frame.escape_px.y));
    if (r.frame.escape_found) {
      EXPECT_GE(r.frame.escape_px.x, 0.0);
      EXPECT_LT(r.frame.escape_px.x, r.frame.size.width);
      EXPECT_GE(r.frame.escape_px.y, 0.0);
      EXPECT_LT(r.frame.escape_px.y, r.frame.size.height);
    }
    ++fold.images;
    fold.safe += safe ? 1 : 0;
    fold.no_escape += r.frame.escape_found ? 0 : 1;
    fold.pixel_balanced_accuracy += 0.5 * (tpr + tnr);
  }
  fold.pixel_balanced_accuracy /= std::max(1, fold.images);
  std::printf("  safe-escape share %d/%d, no escape %d/%d, mean pixel balanced accuracy %.3f\n", fold.safe,
              fold.images, fold.no_escape, fold.images, fold.pixel_balanced_accuracy);
  return fold;
}

struct Fold {
  FoldResult seen;    // the training images themselves
  FoldResult unseen;  // the other half
};

Fold run_fold(const std::vector<Labelled>& data, int train_parity) {
  const SuperpixelConfig config;
  std::vector<TrainingSample> train;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (static_cast<int>(i % 2) == train_parity) train.push_back({data[i].bgr, data[i].free_mask, data[i].name});
  }
  const TrainingResult trained = train_water_model(train, config);
  const SuperpixelDetector detector(config, trained.model);
  std::printf("train on the %s images (sorted by name): %zu prototypes, tau %.1f, superpixel balanced accuracy %.3f\n",
              train_parity == 0 ? "even" : "odd", trained.model.prototypes.size(), trained.model.ssd_threshold,
              trained.model.training.balanced_accuracy);
  Fold fold;
  std::printf(" training images:\n");
  fold.seen = evaluate(detector, data, train_parity);
  std::printf(" test images:\n");
  fold.unseen = evaluate(detector, data, 1 - train_parity);
  return fold;
}

TEST(SuimHalfSplit, TrainOnHalfTestOnTheOtherHalf) {
  if (!fs::is_directory(kSuimDir / "images")) {
    GTEST_SKIP() << "SUIM test images not found at " << kSuimDir.string() << " (see /work/shared/data/README.md)";
  }
  const std::vector<Labelled> data = load_suim();
  ASSERT_EQ(data.size(), 8u) << "expected the 8 SUIM test samples";
  const Fold even = run_fold(data, 0);
  const Fold odd = run_fold(data, 1);
  EXPECT_EQ(even.unseen.images, 4);
  EXPECT_EQ(odd.unseen.images, 4);
  // On the images it was trained on, the chain (SUIM decoding, resizing, SLIC, prototypes, threshold) must
  // separate open water from the rest well. On unseen photographs of other scenes the colour model carries
  // over poorly (docs/baseline.md): those numbers are reported, not asserted.
  EXPECT_GT(even.seen.pixel_balanced_accuracy, 0.75);
  EXPECT_GT(odd.seen.pixel_balanced_accuracy, 0.75);
  RecordProperty("safe_share_test_half_a", std::to_string(even.unseen.safe) + "/" + std::to_string(even.unseen.images));
  RecordProperty("safe_share_test_half_b", std::to_string(odd.unseen.safe) + "/" + std::to_string(odd.unseen.images));
}

}  // namespace
}  // namespace tidewatch::baseline
