#include "tidewatch/sim/vehicle_scene.hpp"

namespace tidewatch::sim {

void SimulatedVehicleScene::describe(ParamList& list, const char* goal_help) {
  {
    ScopedPrefix s(list, "vehicle");
    vehicle.describe(list);
  }
  {
    ScopedPrefix s(list, "render");
    render.describe(list);
  }
  {
    ScopedPrefix s(list, "course");
    course.describe(list);
  }
  {
    ScopedPrefix s(list, "pool");
    pool.describe(list);
  }
  list.add("frame_rate_hz", &frame_rate_hz, 0.5, 120.0, "Hz", "camera frames per second of simulated time");
  list.add("vehicle_radius_m", &vehicle_radius_m, 0.01, 5.0, "m", "collision sphere radius");
  list.add("camera_forward_m", &camera_forward_m, -1.0, 1.0, "m", "camera position ahead of the vehicle centre");
  list.add("goal_radius_m", &goal_radius_m, 0.05, 100.0, "m", goal_help);
}

void SimulatedVehicleScene::validate() const {
  vehicle.validate();
  render.validate();
}

}  // namespace tidewatch::sim
