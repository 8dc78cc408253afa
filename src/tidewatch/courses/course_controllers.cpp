#include "tidewatch/courses/course_controllers.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include "tidewatch/baseline/detector.hpp"
#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::courses {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

ControllerOutput from_control(const ControlOutput& c, bool processed, double ms) {
  ControllerOutput out;
  out.trusted = processed && c.source != EscapeSource::kNeutral;
  out.setpoints = c.setpoints;
  out.source = c.source;
  out.processing_ms = ms;
  return out;
}

class UdcpController : public CourseController {
 public:
  explicit UdcpController(const underwater::UnderwaterConfig& c) : pipeline_(c) {}
  ControllerOutput control(const cv::Mat& bgr, int index, double time_s) override {
    const auto t0 = std::chrono::steady_clock::now();
    pipeline_.process(bgr, result_, index, time_s);
    return from_control(result_.control, result_.processed, ms_since(t0));
  }

 private:
  underwater::UnderwaterPipeline pipeline_;
  underwater::UnderwaterFrameResult result_;
};

class SuperpixelController : public CourseController {
 public:
  SuperpixelController(const baseline::SuperpixelConfig& c, const baseline::WaterModel& model,
                       const underwater::UnderwaterConfig& u)
      : pipeline_(c, model, u.control, u.thrusters) {}
  ControllerOutput control(const cv::Mat& bgr, int index, double time_s) override {
    const auto t0 = std::chrono::steady_clock::now();
    const baseline::SuperpixelFrameResult r = pipeline_.process(bgr, index, time_s);
    return from_control(r.control, r.processed, ms_since(t0));
  }

 private:
  baseline::SuperpixelPipeline pipeline_;
};

class StraightController : public CourseController {
 public:
  explicit StraightController(double surge) : surge_(surge) {}
  ControllerOutput control(const cv::Mat&, int, double) override {
    ControllerOutput out;
    out.setpoints.surge = surge_;
    out.source = EscapeSource::kRoi;
    return out;
  }

 private:
  double surge_;
};

}  // namespace

std::unique_ptr<CourseController> make_udcp_controller(const underwater::UnderwaterConfig& config) {
  return std::make_unique<UdcpController>(config);
}

std::unique_ptr<CourseController> make_superpixel_controller(const baseline::SuperpixelConfig& config,
                                                             const baseline::WaterModel& model,
                                                             const underwater::UnderwaterConfig& control) {
  return std::make_unique<SuperpixelController>(config, model, control);
}

std::unique_ptr<CourseController> make_straight_controller(double surge) {
  return std::make_unique<StraightController>(surge);
}

std::vector<baseline::TrainingSample> course_training_samples(long seed, int frames, const CourseOptions& options,
                                                              const UnderwaterRenderer& renderer) {
  std::vector<baseline::TrainingSample> samples;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kViewsPerCourse = 4;
  constexpr double kPi = 3.14159265358979323846;
  UnderwaterWorld world;
  for (int i = 0; i < frames; ++i) {
    if (i % kViewsPerCourse == 0) {
      world = UnderwaterWorld::course(static_cast<std::uint64_t>(seed + i / kViewsPerCourse), options);
    }
    // A pose in open water: redraw (bounded) until the camera is at least 0.5 m from every surface.
    CameraPose pose;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double x = options.length_m * u(rng);
      const double y = (options.half_width_m - 0.5) * (2.0 * u(rng) - 1.0);
      pose.position_m = Eigen::Vector3d(x, y, options.cruise_z_m);
      pose.yaw_rad = (2.0 * u(rng) - 1.0) * kPi / 3.0;
      if (world.clearance_m(pose.position_m) > 0.5) break;
    }
    const UnderwaterFrame f = renderer.render(world, pose, i, 0.1 * i);
    baseline::TrainingSample s;
    s.bgr = f.bgr;
    s.free_mask = f.free_mask;
    s.name = "course " + std::to_string(seed + i / kViewsPerCourse) + " view " + std::to_string(i % kViewsPerCourse);
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace tidewatch::courses
