#pragma once
// The simulated vehicle and the world it flies in, as `sim vehicle` and `sim courses` both configure
// them (docs/vehicle_sim.md).
#include "tidewatch/core/params.hpp"
#include "tidewatch/sim/rov_dynamics.hpp"
#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {

/// The simulated vehicle and the world it flies in, as `sim vehicle` and `sim courses` both configure
/// them (the same keys under vehicle., render., course., pool. and the four below).
struct SimulatedVehicleScene {
  SimulatedRovConfig vehicle;
  UnderwaterSimConfig render;      ///< camera, water and particles; its scene keys are not used
  CourseOptions course;
  PoolOptions pool;
  double frame_rate_hz = 10.0;     ///< camera frames (and controller steps) per second of simulated time
  double vehicle_radius_m = 0.25;  ///< collision sphere (OpenROV 2.8: about 30 x 20 x 15 cm)
  double camera_forward_m = 0.15;  ///< camera ahead of the vehicle centre, on the body x axis
  double goal_radius_m = 1.0;      ///< the run / flight ends successfully within this distance of the goal

  /// Lists the keys above; `goal_help` is goal_radius_m's description.
  void describe(ParamList& list, const char* goal_help);
  void validate() const;
};

}  // namespace tidewatch::sim
