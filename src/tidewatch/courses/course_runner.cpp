#include "tidewatch/courses/course_runner.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tidewatch/link/ardusub.hpp"

namespace tidewatch::courses {

void ClosedLoopConfig::describe(ParamList& list) {
  SimulatedVehicleScene::describe(list, "reaching the goal within this ends the flight");
  list.add("duration_s", &duration_s, 0.1, 1e5, "s", "simulated time limit of one flight (timeout)");
  list.add("goal_rule", &goal_rule, {"line", "horizontal", "sphere"},
           "goal reached: line = crossed the finish line goal_radius_m before the goal, horizontal / sphere = "
           "within goal_radius_m of it in the plane / in 3D");
  list.add("stall_window_s", &stall_window_s, 0.0, 1e5, "s", "stall rule window (0 = off)");
  list.add("stall_distance_m", &stall_distance_m, 0.0, 100.0, "m", "stalled: moved less than this over the window");
  list.add("pool_vehicle_radius_m", &pool_vehicle_radius_m, 0.01, 0.24, "m", "collision sphere in the pool");
  list.add("pool_goal_radius_m", &pool_goal_radius_m, 0.0, 10.0, "m", "goal radius in the pool (0 = no goal)");
  list.add("pool_duration_s", &pool_duration_s, 0.1, 1e5, "s", "simulated time in the pool");
}

const char* to_string(FlightOutcome outcome) {
  switch (outcome) {
    case FlightOutcome::kGoal:
      return "goal";
    case FlightOutcome::kCollision:
      return "collision";
    case FlightOutcome::kTimeout:
      return "timeout";
  }
  return "?";
}

ClosedLoopConfig scene_config(const ClosedLoopConfig& config, const CourseScene& scene) {
  ClosedLoopConfig c = config;
  if (scene.vehicle_radius_m >= 0.0) c.vehicle_radius_m = scene.vehicle_radius_m;
  if (scene.goal_radius_m >= 0.0) c.goal_radius_m = scene.goal_radius_m;
  if (scene.duration_s >= 0.0) c.duration_s = scene.duration_s;
  return c;
}

CourseScene make_pool_scene(const ClosedLoopConfig& config) {
  CourseScene pool;
  pool.name = "pool";
  pool.world = UnderwaterWorld::pool(config.pool);
  pool.vehicle_radius_m = config.pool_vehicle_radius_m;
  pool.goal_radius_m = config.pool_goal_radius_m;
  pool.duration_s = config.pool_duration_s;
  pool.stall_check = false;
  return pool;
}

FlightResult fly(const UnderwaterWorld& world, const UnderwaterRenderer& renderer, CourseController& controller,
                 const ClosedLoopConfig& config, bool stall_check) {
  // The vehicle at the scene's start, facing the goal (as `sim vehicle`).
  RovState start;
  start.x_m = world.start_m.x();
  start.y_m = world.start_m.y();
  start.z_m = world.start_m.z();
  start.yaw_rad = std::atan2(world.goal_m.y() - world.start_m.y(), world.goal_m.x() - world.start_m.x());
  SimulatedRovConfig vehicle_config = config.vehicle;
  vehicle_config.dynamics.surface_z_m = world.surface_z_m();
  SimulatedRov rov(vehicle_config, start);
  link::ArduSubMapping mapping;
  mapping.target_system = static_cast<std::uint8_t>(vehicle_config.system_id);

  auto centre = [&]() {
    const auto& s = rov.state();
    return Eigen::Vector3d(s.x_m, s.y_m, s.z_m);
  };
  FlightResult r;
  r.min_clearance_m = world.clearance_m(centre()) - config.vehicle_radius_m;
  r.min_z_m = r.max_z_m = centre().z();
  const double frame_period_s = 1.0 / config.frame_rate_hz;
  const double h = vehicle_config.dynamics.step_s;
  bool collided = false;
  for (int k = 0;; ++k) {
    const double t = rov.time_s();
    // 1. The camera view at the vehicle's pose.
    const auto& s = rov.state();
    CameraPose pose;
    pose.position_m = centre() + config.camera_forward_m * Eigen::Vector3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0.0);
    pose.yaw_rad = s.yaw_rad;
    const UnderwaterFrame view = renderer.render(world, pose, k, t);
    // 2. The controller's answer, as the MANUAL_CONTROL message the vehicle would receive.
    const ControllerOutput out = controller.control(view.bgr, k, t);
    r.processing_ms_total += out.processing_ms;
    const link::ManualControl message =
        out.trusted ? link::manual_control_from_setpoints(out.setpoints, mapping) : link::neutral_manual_control(mapping);
    rov.on_manual_control(message);
    if (!out.trusted) ++r.neutral_frames;
    if (out.trusted && out.source == EscapeSource::kUpwardFallback) ++r.fallback_frames;
    // 3. One frame period of dynamics, checking for collisions at every step.
    const double t_next = t + frame_period_s;
    while (rov.time_s() + 0.5 * h <= t_next) {
      const Eigen::Vector3d before = centre();
      rov.step();
      r.distance_m += (centre() - before).norm();
      r.min_z_m = std::min(r.min_z_m, centre().z());
      r.max_z_m = std::max(r.max_z_m, centre().z());
      const double c = world.clearance_m(centre()) - config.vehicle_radius_m;
      r.min_clearance_m = std::min(r.min_clearance_m, c);
      if (world.collides(centre(), config.vehicle_radius_m)) {
        collided = true;
        break;
      }
    }
    FlightSample sample;
    sample.time_s = rov.time_s();
    sample.position_m = centre();
    sample.yaw_rad = rov.state().yaw_rad;
    sample.clearance_m = world.clearance_m(centre()) - config.vehicle_radius_m;
    sample.setpoints = rov.setpoints();
    sample.source = out.trusted ? out.source : EscapeSource::kNeutral;
    r.trajectory.push_back(sample);
    r.frames = k + 1;
    if (collided) {
      r.outcome = FlightOutcome::kCollision;
      const int nearest = world.nearest(centre());
      r.collision_with = nearest < 0 ? std::string("seabed") : world.primitives()[static_cast<std::size_t>(nearest)].label;
      break;
    }
    const Eigen::Vector3d to_goal = world.goal_m - centre();
    bool at_goal = false;
    if (config.goal_rule == "line") {
      const Eigen::Vector2d course = (world.goal_m - world.start_m).head<2>();
      const double length = course.norm();
      at_goal = length > 0.0 && (centre() - world.start_m).head<2>().dot(course / length) >= length - config.goal_radius_m;
    } else if (config.goal_rule == "horizontal") {
      at_goal = to_goal.head<2>().norm() <= config.goal_radius_m;
    } else {
      at_goal = to_goal.norm() <= config.goal_radius_m;
    }
    if (config.goal_radius_m > 0.0 && at_goal) {
      r.outcome = FlightOutcome::kGoal;
      break;
    }
    if (rov.time_s() >= config.duration_s - 0.5 * h) {
      r.outcome = FlightOutcome::kTimeout;
      break;
    }
    // The stall rule: compare with the sample one window ago.
    const int window = static_cast<int>(std::lround(config.stall_window_s * config.frame_rate_hz));
    if (stall_check && config.stall_window_s > 0.0 && window >= 1 && static_cast<int>(r.trajectory.size()) > window) {
      const FlightSample& then = r.trajectory[r.trajectory.size() - 1 - static_cast<std::size_t>(window)];
      if ((centre() - then.position_m).norm() < config.stall_distance_m) {
        r.outcome = FlightOutcome::kTimeout;
        r.stalled = true;
        break;
      }
    }
  }
  r.time_s = rov.time_s();
  r.final_position_m = centre();
  r.distance_to_goal_m = (centre() - world.goal_m).norm();
  return r;
}

std::vector<CourseRun> run_benchmark(const std::vector<CourseScene>& scenes, const std::vector<ControllerFactory>& methods,
                                     const ClosedLoopConfig& config, int threads,
                                     const std::function<void(int, int)>& progress) {
  if (threads < 1) throw std::invalid_argument("run_benchmark: threads = " + std::to_string(threads) + ", expected >= 1");
  config.validate();
  const UnderwaterRenderer renderer(config.render);
  const int total = static_cast<int>(scenes.size() * methods.size());
  std::vector<CourseRun> runs(static_cast<std::size_t>(total));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  int done = 0;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      const int job = next.fetch_add(1);
      if (job >= total || failed.load()) return;
      try {
        CourseRun& run = runs[static_cast<std::size_t>(job)];
        run.scene = job / static_cast<int>(methods.size());
        run.method = job % static_cast<int>(methods.size());
        std::unique_ptr<CourseController> controller = methods[static_cast<std::size_t>(run.method)].make();
        const CourseScene& scene = scenes[static_cast<std::size_t>(run.scene)];
        run.flight = fly(scene.world, renderer, *controller, scene_config(config, scene), scene.stall_check);
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) progress(done, total);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  const int n_threads = std::min(threads, std::max(1, total));
  std::vector<std::thread> pool;
  for (int i = 1; i < n_threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return runs;
}

std::vector<CourseScene> make_courses(long seed, int n, const CourseOptions& options) {
  std::vector<CourseScene> scenes;
  scenes.reserve(static_cast<std::size_t>(std::max(0, n)));
  for (int i = 0; i < n; ++i) {
    CourseScene s;
    s.name = "course";
    s.seed = seed + i;
    s.world = UnderwaterWorld::course(static_cast<std::uint64_t>(s.seed), options);
    scenes.push_back(std::move(s));
  }
  return scenes;
}

std::vector<MethodSummary> summarise(const std::vector<CourseRun>& runs, const std::vector<ControllerFactory>& methods,
                                     const std::function<bool(int scene)>& include) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<MethodSummary> out;
  for (std::size_t m = 0; m < methods.size(); ++m) {
    MethodSummary s;
    s.method = methods[m].name;
    double dist_collision = 0.0, dist_all = 0.0, clearance_sum = 0.0, processing = 0.0;
    double worst = std::numeric_limits<double>::infinity();
    long fallback = 0;
    for (const CourseRun& r : runs) {
      if (r.method != static_cast<int>(m) || (include && !include(r.scene))) continue;
      const FlightResult& f = r.flight;
      ++s.flights;
      dist_all += f.distance_m;
      s.frames += f.frames;
      processing += f.processing_ms_total;
      fallback += f.fallback_frames;
      switch (f.outcome) {
        case FlightOutcome::kGoal:
          ++s.goal;
          break;
        case FlightOutcome::kTimeout:
          ++s.timeout;
          break;
        case FlightOutcome::kCollision:
          ++s.collision;
          dist_collision += f.distance_m;
          break;
      }
      if (f.outcome != FlightOutcome::kCollision) {
        clearance_sum += f.min_clearance_m;
        worst = std::min(worst, f.min_clearance_m);
      }
    }
    const int free_flights = s.goal + s.timeout;
    if (s.flights > 0) {
      s.collision_free_share = static_cast<double>(free_flights) / s.flights;
      s.goal_share = static_cast<double>(s.goal) / s.flights;
      s.timeout_share = static_cast<double>(s.timeout) / s.flights;
      s.mean_distance_m = dist_all / s.flights;
    }
    s.mean_distance_to_collision_m = s.collision > 0 ? dist_collision / s.collision : nan;
    s.distance_per_collision_m = s.collision > 0 ? dist_all / s.collision : std::numeric_limits<double>::infinity();
    s.mean_min_clearance_m = free_flights > 0 ? clearance_sum / free_flights : nan;
    s.worst_min_clearance_m = free_flights > 0 ? worst : nan;
    s.mean_processing_ms = s.frames > 0 ? processing / static_cast<double>(s.frames) : nan;
    s.control_rate_hz = s.mean_processing_ms > 0.0 ? 1000.0 / s.mean_processing_ms : nan;
    s.fallback_share = s.frames > 0 ? static_cast<double>(fallback) / static_cast<double>(s.frames) : 0.0;
    out.push_back(s);
  }
  return out;
}

namespace {
std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "inf";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}
std::string percent(double share) { return fixed(100.0 * share, 1) + " %"; }
}  // namespace

std::string markdown_table(const std::vector<MethodSummary>& summaries) {
  std::ostringstream o;
  o << "| method | flights | collision-free | reached goal | timed out | collided | mean distance before a "
       "collision (m) | distance per collision (m) | min clearance, mean / worst (m) | fallback frames | control "
       "rate (frames/s) |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodSummary& s : summaries) {
    o << "| " << s.method << " | " << s.flights << " | " << percent(s.collision_free_share) << " | "
      << percent(s.goal_share) << " | " << percent(s.timeout_share) << " | " << s.collision << " | "
      << fixed(s.mean_distance_to_collision_m, 1) << " | " << fixed(s.distance_per_collision_m, 1) << " | "
      << fixed(s.mean_min_clearance_m, 2) << " / " << fixed(s.worst_min_clearance_m, 2) << " | "
      << percent(s.fallback_share) << " | " << fixed(s.control_rate_hz, 0) << " |\n";
  }
  return o.str();
}

cv::Mat draw_top_view(const UnderwaterWorld& world, double z_cut_m, const std::vector<const FlightResult*>& flights,
                      const std::vector<cv::Scalar>& colours_bgr, double px_per_m, const std::string& title,
                      double goal_radius_m) {
  if (!(px_per_m > 0.0)) throw std::invalid_argument("draw_top_view: px_per_m must be > 0");
  const double margin_m = 0.5;
  const double x0 = world.x_min_m - margin_m, x1 = world.x_max_m + margin_m;
  const double y0 = world.y_min_m - margin_m, y1 = world.y_max_m + margin_m;
  const int title_px = 22;
  const int w = std::max(1, static_cast<int>(std::lround((x1 - x0) * px_per_m)));
  const int hgt = std::max(1, static_cast<int>(std::lround((y1 - y0) * px_per_m)));
  // x to the right, y up (left of the direction of travel is up on the picture).
  cv::Mat img(hgt + title_px, w, CV_8UC3, cv::Scalar(245, 235, 215));
  auto to_px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - x0) * px_per_m)),
                     title_px + static_cast<int>(std::lround((y1 - y) * px_per_m)));
  };
  // Obstacles: every pixel whose centre lies inside an obstacle at height z_cut_m (exact: clearance < 0).
  for (int v = 0; v < hgt; ++v) {
    for (int u = 0; u < w; ++u) {
      const double x = x0 + (u + 0.5) / px_per_m, y = y1 - (v + 0.5) / px_per_m;
      double d = std::numeric_limits<double>::infinity();
      for (const Primitive& p : world.primitives()) d = std::min(d, signed_distance(p, Eigen::Vector3d(x, y, z_cut_m)));
      if (d < 0.0) {
        img.at<cv::Vec3b>(v + title_px, u) = cv::Vec3b(70, 70, 70);
      }
    }
  }
  cv::circle(img, to_px(world.start_m.x(), world.start_m.y()), std::max(3, static_cast<int>(0.3 * px_per_m)),
             cv::Scalar(0, 160, 0), 2, cv::LINE_AA);
  if (goal_radius_m > 0.0) {
    cv::circle(img, to_px(world.goal_m.x(), world.goal_m.y()), std::max(3, static_cast<int>(goal_radius_m * px_per_m)),
               cv::Scalar(0, 160, 0), 2, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const FlightResult* f = flights[i];
    if (f == nullptr) continue;
    const cv::Scalar colour = colours_bgr.empty() ? cv::Scalar(0, 0, 255) : colours_bgr[i % colours_bgr.size()];
    cv::Point prev = to_px(world.start_m.x(), world.start_m.y());
    for (const FlightSample& s : f->trajectory) {
      const cv::Point p = to_px(s.position_m.x(), s.position_m.y());
      cv::line(img, prev, p, colour, 2, cv::LINE_AA);
      prev = p;
    }
    if (f->outcome == FlightOutcome::kCollision) {
      cv::drawMarker(img, prev, colour, cv::MARKER_TILTED_CROSS, 12, 2, cv::LINE_AA);
    } else if (f->outcome == FlightOutcome::kTimeout) {
      cv::drawMarker(img, prev, colour, cv::MARKER_SQUARE, 10, 2, cv::LINE_AA);
    }
  }
  cv::putText(img, title, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  return img;
}

}  // namespace tidewatch::courses
