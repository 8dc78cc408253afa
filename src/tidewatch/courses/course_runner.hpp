#pragma once
// Closed-loop flights of the simulated ROV through obstacle courses, in-process (the course
// benchmark, `tidewatch sim courses`). See docs/courses.md.
//
// One flight is exactly what `tidewatch sim vehicle` does with a controller on the other end of its
// sockets, without the sockets: at every frame period (lock-step, simulated time) the camera view at the
// vehicle's pose is rendered by UnderwaterRenderer, the controller turns it into setpoints, the setpoints
// become a MANUAL_CONTROL message (link::manual_control_from_setpoints, as `avoid --mavlink` sends it;
// neutral when the controller's output cannot be trusted), the vehicle (SimulatedRov) takes that message
// through its own decoding and ThrusterMixer, and the dynamics advance by one frame period with a
// collision check (a sphere of vehicle_radius_m against UnderwaterWorld::collides) at every integration
// step. A flight ends at a collision, within goal_radius_m of the goal, or at duration_s.
//
// The benchmark flies every (scene, method) pair as an independent job; jobs run on `threads` worker
// threads and every result depends only on its job (the renderer, the world and the vehicle are
// deterministic), so the results are the same whatever the thread count -- except the measured
// processing times, which are wall-clock.
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/core/control_types.hpp"
#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_world.hpp"
#include "tidewatch/sim/vehicle_scene.hpp"

namespace tidewatch::courses {

// The test world the flights happen in.
using sim::CameraPose;
using sim::CourseOptions;
using sim::Primitive;
using sim::RovState;
using sim::SimulatedRov;
using sim::SimulatedRovConfig;
using sim::UnderwaterFrame;
using sim::UnderwaterRenderer;
using sim::UnderwaterWorld;

/// Everything one closed-loop flight needs besides the scene and the controller. The keys are those of
/// `tidewatch sim vehicle` (`tidewatch config --dump sim_vehicle`) plus duration_s.
struct ClosedLoopConfig : sim::SimulatedVehicleScene {
  double duration_s = 120.0;       ///< simulated time limit of one flight (then: timeout)
  /// When the goal counts as reached: "line" (default) = the vehicle crossed the finish line, the plane
  /// across the course goal_radius_m before the goal (perpendicular to start -> goal), anywhere across the
  /// channel and at any height; "horizontal" = within goal_radius_m of the goal in the horizontal plane;
  /// "sphere" = within goal_radius_m in 3D (as `sim vehicle`).
  std::string goal_rule = "line";
  /// A flight that moved less than stall_distance_m (vehicle centre, straight-line) over the last
  /// stall_window_s ends as a timeout (stalled) -- a hovering vehicle would only burn frames. 0 = off.
  double stall_window_s = 20.0;
  double stall_distance_m = 0.5;
  // The pool's own settings (the paper's pool is 0.5 m deep: the course's 0.25 m collision sphere would
  // touch the floor at mid-depth).
  double pool_vehicle_radius_m = 0.1;  ///< OpenROV 2.8: 15 cm high
  double pool_goal_radius_m = 0.0;     ///< 0 = no goal: the pool is flown for pool_duration_s
  double pool_duration_s = 60.0;

  void describe(ParamList& list);
};

/// One step of a controller: the setpoints for the frame just seen.
struct ControllerOutput {
  /// false: the output cannot be trusted (frame not processed) and the vehicle gets neutral input.
  bool trusted = true;
  Setpoints setpoints;
  EscapeSource source = EscapeSource::kRoi;
  double processing_ms = 0.0;  ///< wall-clock time the controller spent on this frame
};

/// A closed-loop controller: one instance per flight (it may keep state between frames).
class CourseController {
 public:
  virtual ~CourseController() = default;
  virtual ControllerOutput control(const cv::Mat& bgr, int index, double time_s) = 0;
};

/// A named way of making a fresh controller for each flight. The factory is called from worker threads
/// (one call per flight) and must be safe to call concurrently.
struct ControllerFactory {
  std::string name;
  std::function<std::unique_ptr<CourseController>()> make;
};

/// One scene of the benchmark.
struct CourseScene {
  std::string name;         ///< "course", "pool"
  long seed = -1;           ///< the course seed (-1 for the pool)
  UnderwaterWorld world;
  // Per-scene overrides of the config (negative = the config's value; goal_radius_m = 0 = no goal).
  double vehicle_radius_m = -1.0;
  double goal_radius_m = -1.0;
  double duration_s = -1.0;
  bool stall_check = true;
};
/// The pool scene with its overrides from config (pool_*).
CourseScene make_pool_scene(const ClosedLoopConfig& config);

enum class FlightOutcome { kGoal, kCollision, kTimeout };
const char* to_string(FlightOutcome outcome);

/// The vehicle after one frame period.
struct FlightSample {
  double time_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double clearance_m = 0.0;  ///< to the vehicle sphere (clearance of the centre minus vehicle_radius_m)
  Setpoints setpoints;  ///< what the vehicle was commanded during this period
  EscapeSource source = EscapeSource::kRoi;
};

struct FlightResult {
  FlightOutcome outcome = FlightOutcome::kTimeout;
  bool stalled = false;          ///< a timeout ended early by the stall rule
  int frames = 0;
  double time_s = 0.0;           ///< simulated
  double distance_m = 0.0;       ///< path length flown (until the collision, if any)
  double min_clearance_m = 0.0;  ///< smallest clearance to the vehicle sphere over every integration step
  double distance_to_goal_m = 0.0;
  std::string collision_with;    ///< label of the primitive hit ("seabed" for the floor)
  Eigen::Vector3d final_position_m = Eigen::Vector3d::Zero();
  double min_z_m = 0.0, max_z_m = 0.0;  ///< vehicle centre height range
  int fallback_frames = 0;       ///< frames whose command came from the fallback (no valid escape)
  int neutral_frames = 0;        ///< frames whose command was neutral (untrusted)
  double processing_ms_total = 0.0;  ///< sum of the controller's processing times
  std::vector<FlightSample> trajectory;  ///< one sample per frame
};

/// Flies one flight. `renderer` must have been built from config.render.
FlightResult fly(const UnderwaterWorld& world, const UnderwaterRenderer& renderer, CourseController& controller,
                 const ClosedLoopConfig& config, bool stall_check = true);
/// The config with a scene's overrides applied.
ClosedLoopConfig scene_config(const ClosedLoopConfig& config, const CourseScene& scene);

/// Result of one (scene, method) job.
struct CourseRun {
  int scene = 0;   ///< index into the scenes
  int method = 0;  ///< index into the methods
  FlightResult flight;
};

/// Flies every scene with every method on `threads` worker threads (>= 1). Results are ordered by
/// (scene, method). `progress(done, total)` is called after each job, from the worker threads, one
/// call at a time. The first exception of a job is rethrown after the workers stopped.
std::vector<CourseRun> run_benchmark(const std::vector<CourseScene>& scenes, const std::vector<ControllerFactory>& methods,
                                     const ClosedLoopConfig& config, int threads,
                                     const std::function<void(int, int)>& progress = {});

/// The courses of the benchmark: scene i is UnderwaterWorld::course(seed + i, config.course).
std::vector<CourseScene> make_courses(long seed, int n, const CourseOptions& options);

/// Per-method summary over a set of flights.
struct MethodSummary {
  std::string method;
  int flights = 0;
  int goal = 0, collision = 0, timeout = 0;
  double collision_free_share = 0.0;       ///< (goal + timeout) / flights
  double goal_share = 0.0, timeout_share = 0.0;
  double mean_distance_to_collision_m = 0.0;  ///< over the flights ending in a collision (NaN if none)
  double distance_per_collision_m = 0.0;   ///< total distance flown / collisions (inf if none)
  double mean_distance_m = 0.0;            ///< over all flights
  double mean_min_clearance_m = 0.0;       ///< mean of the per-flight minimum over the collision-free flights (NaN if none)
  double worst_min_clearance_m = 0.0;      ///< smallest per-flight minimum over the collision-free flights (NaN if none)
  double mean_processing_ms = 0.0;         ///< per frame, over all frames
  double control_rate_hz = 0.0;            ///< 1000 / mean_processing_ms
  double fallback_share = 0.0;             ///< frames in the fallback / all frames
  long frames = 0;
};

/// Summaries of the runs whose scene satisfies `include` (e.g. only the courses), one per method in order.
std::vector<MethodSummary> summarise(const std::vector<CourseRun>& runs, const std::vector<ControllerFactory>& methods,
                                     const std::function<bool(int scene)>& include = {});

/// The markdown table of the summaries (one row per method).
std::string markdown_table(const std::vector<MethodSummary>& summaries);

/// Top view of a scene (obstacles cut at the height z_cut_m, start, goal) with trajectories drawn over
/// it; `colours_bgr` one per trajectory. Scale: pixels per metre. The goal is drawn as a circle of
/// goal_radius_m (none when 0).
cv::Mat draw_top_view(const UnderwaterWorld& world, double z_cut_m, const std::vector<const FlightResult*>& flights,
                      const std::vector<cv::Scalar>& colours_bgr, double px_per_m, const std::string& title,
                      double goal_radius_m = 1.0);

}  // namespace tidewatch::courses
