// Training (k-means prototypes, threshold choice), the two-colour classification, and the model file.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/baseline/water_model.hpp"

namespace tidewatch::baseline {
namespace {

const cv::Scalar kWater(150, 90, 20);     // BGR, blue water
const cv::Scalar kObstacle(60, 140, 200); // BGR, sand / reef

struct Scene {
  cv::Mat bgr;
  cv::Mat free_mask;  // 255 = water
};

// Water with `n` random sand-coloured discs and boxes, per-pixel noise; the mask is the exact truth.
Scene two_colour_scene(cv::Size size, std::uint32_t seed, int n = 3, double noise_sigma = 4.0) {
  std::mt19937 rng(seed);
  Scene s;
  s.bgr = cv::Mat(size, CV_8UC3, kWater);
  s.free_mask = cv::Mat(size, CV_8U, cv::Scalar(255));
  std::uniform_int_distribution<int> ux(0, size.width - 1), uy(0, size.height - 1), ur(size.height / 10, size.height / 4);
  for (int i = 0; i < n; ++i) {
    const cv::Point c(ux(rng), uy(rng));
    const int r = ur(rng);
    if (i % 2 == 0) {
      cv::circle(s.bgr, c, r, kObstacle, cv::FILLED);
      cv::circle(s.free_mask, c, r, cv::Scalar(0), cv::FILLED);
    } else {
      const cv::Rect box(c.x - r, c.y - r / 2, 2 * r, r);
      cv::rectangle(s.bgr, box, kObstacle, cv::FILLED);
      cv::rectangle(s.free_mask, box, cv::Scalar(0), cv::FILLED);
    }
  }
  std::normal_distribution<double> noise(0.0, noise_sigma);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      auto& p = s.bgr.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<unsigned char>(p[c] + noise(rng));
    }
  }
  return s;
}

SuperpixelConfig small_config() {
  SuperpixelConfig c;
  c.frame.width_px = 160;
  c.frame.height_px = 120;
  c.slic.region_size_px = 10;
  return c;
}

// ---- k-means --------------------------------------------------------------------------------------

double ssd(const cv::Vec3d& a, const cv::Vec3d& b) { return (a - b).dot(a - b); }

TEST(FitPrototypes, ConvergedFitIsAFixedPointOfLloydAndDeterministic) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    for (int k : {1, 2, 4, 7}) {
      std::mt19937 rng(seed * 100 + static_cast<std::uint32_t>(k));
      std::normal_distribution<double> n(0.0, 3.0);
      std::vector<cv::Vec3d> points;
      for (int cluster = 0; cluster < 5; ++cluster) {
        const cv::Vec3d centre(20.0 * cluster, -10.0 * cluster, 5.0 * (cluster % 2));
        for (int i = 0; i < 40; ++i) points.push_back(centre + cv::Vec3d(n(rng), n(rng), n(rng)));
      }
      const PrototypeFit fit = fit_prototypes(points, k, 500, seed);
      ASSERT_EQ(static_cast<int>(fit.centres.size()), k);
      ASSERT_TRUE(fit.converged);
      // Reference: every point's nearest centre by brute force; every centre the mean of its points.
      std::vector<cv::Vec3d> sum(fit.centres.size(), cv::Vec3d(0, 0, 0));
      std::vector<int> count(fit.centres.size(), 0);
      double inertia = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const int a = fit.assignment[i];
        for (std::size_t c = 0; c < fit.centres.size(); ++c) {
          EXPECT_LE(ssd(points[i], fit.centres[static_cast<std::size_t>(a)]), ssd(points[i], fit.centres[c]) + 1e-9);
        }
        sum[static_cast<std::size_t>(a)] += points[i];
        ++count[static_cast<std::size_t>(a)];
        inertia += ssd(points[i], fit.centres[static_cast<std::size_t>(a)]);
      }
      EXPECT_NEAR(fit.inertia, inertia, 1e-6 * (1.0 + inertia));
      for (std::size_t c = 0; c < fit.centres.size(); ++c) {
        ASSERT_GT(count[c], 0);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(fit.centres[c][i], sum[c][i] / count[c], 1e-9);
      }
      const PrototypeFit again = fit_prototypes(points, k, 500, seed);
      for (std::size_t c = 0; c < fit.centres.size(); ++c) EXPECT_EQ(fit.centres[c], again.centres[c]);
    }
  }
}

TEST(FitPrototypes, KIsCappedByDistinctPoints) {
  const std::vector<cv::Vec3d> points = {{1, 2, 3}, {1, 2, 3}, {4, 5, 6}, {4, 5, 6}, {4, 5, 6}};
  const PrototypeFit fit = fit_prototypes(points, 8, 10, 1);
  ASSERT_EQ(fit.centres.size(), 2u);
  EXPECT_DOUBLE_EQ(fit.inertia, 0.0);
  EXPECT_THROW(fit_prototypes({}, 2, 10, 1), std::invalid_argument);
}

// ---- threshold ------------------------------------------------------------------------------------

double balanced_accuracy_at(double t, const std::vector<double>& f, const std::vector<double>& o) {
  double tf = 0, to = 0;
  for (double d : f) tf += d <= t;
  for (double d : o) to += d > t;
  return 0.5 * (tf / f.size() + to / o.size());
}

TEST(ChooseThreshold, MaximisesBalancedAccuracyOverEveryCutAgainstBruteForce) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_int_distribution<int> nf(1, 30), no(1, 30);
    std::uniform_real_distribution<double> spread(0.5, 4.0);
    const double sf = spread(rng), so = spread(rng) + 1.0;
    std::vector<double> f(static_cast<std::size_t>(nf(rng))), o(static_cast<std::size_t>(no(rng)));
    // Integers so ties occur.
    for (auto& d : f) d = std::floor(std::abs(std::normal_distribution<double>(0, sf * 3)(rng)));
    for (auto& d : o) d = std::floor(std::abs(std::normal_distribution<double>(so * 4, so * 3)(rng)));
    // Reference: every value in the data (a cut just at it, "<=") is a distinct rule; take the best.
    double best = -1.0;
    for (double t : f) best = std::max(best, balanced_accuracy_at(t, f, o));
    for (double t : o) best = std::max(best, balanced_accuracy_at(t, f, o));
    const ThresholdChoice c = choose_threshold(f, o);
    EXPECT_NEAR(c.balanced_accuracy, best, 1e-12) << "trial " << trial;
    EXPECT_NEAR(balanced_accuracy_at(c.threshold, f, o), c.balanced_accuracy, 1e-12);
    EXPECT_GE(c.threshold, 0.0);
  }
}

TEST(ChooseThreshold, SeparableDataGetsAThresholdBetweenTheClasses) {
  const ThresholdChoice c = choose_threshold({1, 2, 3}, {10, 12});
  EXPECT_DOUBLE_EQ(c.threshold, 6.5);
  EXPECT_DOUBLE_EQ(c.balanced_accuracy, 1.0);
  const ThresholdChoice none = choose_threshold({1, 4}, {});
  EXPECT_DOUBLE_EQ(none.threshold, 4.0);
  EXPECT_THROW(choose_threshold({}, {1}), std::invalid_argument);
}

// ---- the two-colour image: training separates the colours ------------------------------------------

TEST(TwoColourTraining, EveryWaterSuperpixelFreeEveryObstacleSuperpixelNot) {
  const SuperpixelConfig config = small_config();
  std::vector<TrainingSample> samples;
  for (std::uint32_t s : {1u, 2u}) {
    Scene scene = two_colour_scene({160, 120}, s);
    samples.push_back({scene.bgr, scene.free_mask, "scene" + std::to_string(s)});
  }
  const TrainingResult r = train_water_model(samples, config);
  EXPECT_GT(r.model.training.free_examples, 0);
  EXPECT_GT(r.model.training.obstacle_examples, 0);
  EXPECT_DOUBLE_EQ(r.model.training.balanced_accuracy, 1.0);
  const SuperpixelDetector detector(config, r.model);
  for (std::uint32_t s : {3u, 4u, 5u}) {  // unseen layouts, other noise
    const Scene scene = two_colour_scene({160, 120}, s, 4);
    const SuperpixelFrameResult out = detector.process(scene.bgr);
    const auto share = superpixel_free_share(out.superpixels, scene.free_mask);
    int checked = 0;
    for (std::size_t k = 0; k < share.size(); ++k) {
      if (share[k] >= 0.9) {
        EXPECT_EQ(out.is_free[k], 1) << "water superpixel " << k << " scene " << s;
        ++checked;
      } else if (share[k] <= 0.1) {
        EXPECT_EQ(out.is_free[k], 0) << "obstacle superpixel " << k << " scene " << s;
        ++checked;
      }
    }
    EXPECT_GT(checked, static_cast<int>(share.size()) * 8 / 10);
  }
}

TEST(TwoColourTraining, WorksAtLowSlicResolutionAndRejectsBadSamples) {
  SuperpixelConfig config = small_config();
  config.frame.width_px = 320;
  config.frame.height_px = 240;
  config.slic.scale = 0.5;
  const Scene scene = two_colour_scene({640, 480}, 9);
  const TrainingResult r = train_water_model({{scene.bgr, scene.free_mask, "big"}}, config);
  EXPECT_GT(r.model.training.balanced_accuracy, 0.99);
  const SuperpixelDetector detector(config, r.model);
  const SuperpixelFrameResult out = detector.process(scene.bgr);
  EXPECT_EQ(out.superpixels.labels.size(), cv::Size(160, 120));
  EXPECT_EQ(out.frame.free_mask.size(), cv::Size(320, 240));
  EXPECT_EQ(out.labels_px.size(), cv::Size(320, 240));

  try {
    train_water_model({{scene.bgr, cv::Mat(100, 400, CV_8U, cv::Scalar(255)), "odd.png"}}, config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("odd.png"), std::string::npos) << e.what();
  }
  try {
    train_water_model({{scene.bgr, cv::Mat(scene.bgr.size(), CV_8U, cv::Scalar(0)), "nofree.png"}}, config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("free"), std::string::npos) << e.what();
  }
}

// ---- model file ---------------------------------------------------------------------------------------

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("tidewatch_baseline_model_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const Scene scene = two_colour_scene({160, 120}, 21);
    model_ = train_water_model({{scene.bgr, scene.free_mask, "s"}}, small_config()).model;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read_all(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  static void write_all(const std::string& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
  }
  static std::string load_error(const std::string& p) {
    try {
      load_model(p);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
  WaterModel model_;
};

TEST_F(ModelFile, RoundTripGivesIdenticalClassifications) {
  save_model(model_, path("m.yml"));
  const WaterModel loaded = load_model(path("m.yml"));
  ASSERT_EQ(loaded.prototypes.size(), model_.prototypes.size());
  for (std::size_t k = 0; k < loaded.prototypes.size(); ++k) EXPECT_EQ(loaded.prototypes[k], model_.prototypes[k]);
  EXPECT_EQ(loaded.ssd_threshold, model_.ssd_threshold);
  EXPECT_EQ(loaded.lightness_weight, model_.lightness_weight);
  EXPECT_EQ(loaded.training.free_examples, model_.training.free_examples);
  EXPECT_EQ(loaded.training.slic_algorithm, model_.training.slic_algorithm);
  const SuperpixelDetector a(small_config(), model_), b(small_config(), loaded);
  for (std::uint32_t s : {30u, 31u}) {
    const Scene scene = two_colour_scene({160, 120}, s);
    const auto ra = a.process(scene.bgr), rb = b.process(scene.bgr);
    EXPECT_EQ(ra.is_free, rb.is_free);
    EXPECT_EQ(cv::norm(ra.frame.free_mask, rb.frame.free_mask, cv::NORM_INF), 0.0);
    EXPECT_EQ(ra.frame.escape_found, rb.frame.escape_found);
    EXPECT_EQ(ra.frame.escape_px, rb.frame.escape_px);
  }
}

TEST(Classify, ThresholdScaleMovesTheDecisionExactly) {
  SuperpixelConfig config = small_config();
  const Scene scene = two_colour_scene({160, 120}, 41, 3, 12.0);
  const WaterModel model = train_water_model({{scene.bgr, scene.free_mask, "s"}}, config).model;
  for (double scale : {0.25, 1.0, 3.0}) {
    config.classify.ssd_threshold_scale = scale;
    const SuperpixelFrameResult r = SuperpixelDetector(config, model).process(scene.bgr);
    for (std::size_t k = 0; k < r.is_free.size(); ++k) {
      // Reference: brute-force nearest prototype.
      double best = std::numeric_limits<double>::infinity();
      for (const auto& c : model.prototypes) best = std::min(best, ssd(r.features[k], c));
      EXPECT_DOUBLE_EQ(r.nearest_ssd[k], best);
      EXPECT_EQ(r.is_free[k], best <= model.ssd_threshold * scale ? 1 : 0) << "scale " << scale;
    }
  }
}

TEST_F(ModelFile, MissingFileNamesTheFile) {
  const std::string msg = load_error(path("nope.yml"));
  EXPECT_NE(msg.find(path("nope.yml")), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST_F(ModelFile, TruncatedFileAtAnyLengthIsAClearError) {
  save_model(model_, path("m.yml"));
  const std::string full = read_all(path("m.yml"));
  for (double share : {0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95}) {
    const std::size_t n = static_cast<std::size_t>(share * static_cast<double>(full.size()));
    write_all(path("cut.yml"), full.substr(0, n));
    const std::string msg = load_error(path("cut.yml"));
    EXPECT_NE(msg.find(path("cut.yml")), std::string::npos) << "cut at " << n << " of " << full.size() << ": '" << msg << "'";
  }
  // Cut just before the end marker: parses, but the marker is missing.
  const std::size_t marker = full.find("end_of_model");
  ASSERT_NE(marker, std::string::npos);
  write_all(path("cut.yml"), full.substr(0, marker));
  const std::string msg = load_error(path("cut.yml"));
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST_F(ModelFile, CorruptFileIsAClearError) {
  write_all(path("bin.yml"), std::string("\x89PNG\r\n\x1a\n\0\0\0garbage: [", 22));
  EXPECT_NE(load_error(path("bin.yml")).find(path("bin.yml")), std::string::npos);
  save_model(model_, path("m.yml"));
  std::string text = read_all(path("m.yml"));
  const std::size_t at = text.find("ssd_threshold:");
  text.replace(at, std::string("ssd_threshold:").size(), "ssd_thresh0ld:");
  write_all(path("bad.yml"), text);
  const std::string msg = load_error(path("bad.yml"));
  EXPECT_NE(msg.find(path("bad.yml")), std::string::npos) << msg;
  EXPECT_NE(msg.find("ssd_threshold"), std::string::npos) << msg;
}

TEST_F(ModelFile, WrongKindNamesFileAndExpectedKind) {
  {
    cv::FileStorage fs(path("calib.yml"), cv::FileStorage::WRITE);
    fs << "M1" << cv::Mat::eye(3, 3, CV_64F);
  }
  std::string msg = load_error(path("calib.yml"));
  EXPECT_NE(msg.find(path("calib.yml")), std::string::npos) << msg;
  EXPECT_NE(msg.find(kWaterModelKind), std::string::npos) << msg;
  save_model(model_, path("m.yml"));
  std::string text = read_all(path("m.yml"));
  const std::size_t at = text.find(kWaterModelKind);
  text.replace(at, std::string(kWaterModelKind).size(), "tidewatch-udcp-config");
  write_all(path("other.yml"), text);
  msg = load_error(path("other.yml"));
  EXPECT_NE(msg.find("'tidewatch-udcp-config'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::string("expected '") + kWaterModelKind + "'"), std::string::npos) << msg;
  text = read_all(path("m.yml"));
  text.replace(text.find("version: 1"), 10, "version: 7");
  write_all(path("v7.yml"), text);
  msg = load_error(path("v7.yml"));
  EXPECT_NE(msg.find("version 7"), std::string::npos) << msg;
}

TEST_F(ModelFile, UnwritablePathNamesIt) {
  try {
    save_model(model_, path("no/such/dir/m.yml"));
    FAIL() << "no exception";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/m.yml"), std::string::npos) << e.what();
  }
  WaterModel empty;
  EXPECT_THROW(save_model(empty, path("e.yml")), ModelError);
}

}  // namespace
}  // namespace tidewatch::baseline
