#include "tidewatch/sim/vehicle_simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace tidewatch::sim {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

RovState start_state(const UnderwaterWorld& world) {
  RovState s;
  s.x_m = world.start_m.x();
  s.y_m = world.start_m.y();
  s.z_m = world.start_m.z();
  s.yaw_rad = std::atan2(world.goal_m.y() - world.start_m.y(), world.goal_m.x() - world.start_m.x());
  return s;
}

SimulatedRovConfig on_world_surface(SimulatedRovConfig c, const UnderwaterWorld& world) {
  c.dynamics.surface_z_m = world.surface_z_m();
  return c;
}

constexpr std::uint8_t kMavStateCritical = 5;
constexpr std::uint8_t kMavModeFlagSafetyArmed = 128;
constexpr std::uint8_t kMavModeFlagCustomModeEnabled = 1;
constexpr std::uint32_t kArduSubModeManual = 19;

}  // namespace

void VehicleSimulatorConfig::describe(ParamList& list) {
  SimulatedVehicleScene::describe(list, "reaching the goal within this ends the run");
  {
    ScopedPrefix s(list, "link");
    link.describe(list);
    list.add("max_datagrams_per_frame", &max_datagrams_per_frame, 1, 1 << 20, "1",
             "MAVLink datagrams read per frame at most (a flood cannot hold the frame loop)");
  }
  list.add("rest_speed_mps", &rest_speed_mps, 0.0, 1.0, "m/s",
           "at rest (ends a run in the failsafe): speed below this");
  list.add("rest_yaw_rate_radps", &rest_yaw_rate_radps, 0.0, 1.0, "rad/s",
           "at rest (ends a run in the failsafe): yaw rate below this");
}

void VehicleSimulatorConfig::validate() const {
  SimulatedVehicleScene::validate();
  link.validate();
  if (max_datagrams_per_frame < 1) {
    throw ConfigError("link.max_datagrams_per_frame = " + std::to_string(max_datagrams_per_frame) + ": expected >= 1");
  }
}

const char* to_string(VehicleOutcome outcome) {
  switch (outcome) {
    case VehicleOutcome::kRunning: return "running";
    case VehicleOutcome::kCollision: return "collision";
    case VehicleOutcome::kGoal: return "goal";
    case VehicleOutcome::kTimeout: return "timeout";
    case VehicleOutcome::kFailsafe: return "failsafe";
    case VehicleOutcome::kControllerDisconnected: return "controller_disconnected";
  }
  return "?";
}

VehicleSimulator::VehicleSimulator(const VehicleSimulatorConfig& config, const UnderwaterWorld& world,
                                   link::VehiclePort& port, link::FrameServer& frames, const VehicleRunOptions& run)
    : config_(config),
      world_(world),
      port_(port),
      frames_(frames),
      run_(run),
      renderer_(config.render),
      rov_(on_world_surface(config.vehicle, world), start_state(world)) {
  config_.validate();
  totals_.min_clearance_m = world_.clearance_m(centre_m()) - config_.vehicle_radius_m;
}

Eigen::Vector3d VehicleSimulator::centre_m() const {
  const RovState& s = rov_.state();
  return {s.x_m, s.y_m, s.z_m};
}

bool VehicleSimulator::thrust_neutral() const {
  for (double t : rov_.thrusters().thrust) {
    if (t != 0.0) return false;
  }
  return true;
}

std::optional<VehicleFrameRecord> VehicleSimulator::step() {
  if (outcome_ != VehicleOutcome::kRunning) return std::nullopt;
  const std::uint32_t k = next_frame_++;
  VehicleFrameRecord r;
  r.frame = k;
  // 1. The camera view at the vehicle's pose.
  const cv::Mat view = render_view(k);
  // 2. What arrived while the last period was simulated and this view rendered (late input is applied):
  // the socket's buffer is emptied before the controller is asked, so a flood that filled it meanwhile
  // cannot make the kernel drop the answer to this frame.
  receive_pilot_input(false);
  // 3. The view to the controller, and its pilot input for it (lock-step, bounded real-time wait).
  // Waits only while the controller flies the vehicle (or has not started yet) and has the frame; once
  // its input stopped long enough to trip the failsafe, the simulation runs on without waiting.
  const bool lock_step = rov_.pilot_inputs() == 0 || !rov_.failsafe_active();
  if (!frames_.has_client()) frames_.wait_for_client(0.0);  // a (new) controller may connect at any frame
  r.served = frames_.send(link::FrameMessage{k, rov_.time_s(), view}, lock_step ? run_.wait_s : 0.0);
  r.input = receive_pilot_input(lock_step && r.served);
  if (!r.input) ++totals_.frames_without_input;
  // 4. The vehicle's HEARTBEAT.
  send_heartbeat();
  // 5. One frame period of dynamics.
  advance_one_period();
  ++totals_.frames;
  r.time_s = rov_.time_s();
  r.state = rov_.state();
  r.clearance_m = world_.clearance_m(centre_m()) - config_.vehicle_radius_m;
  r.failsafe = rov_.failsafe_active();
  r.setpoints = rov_.setpoints();
  r.pilot_inputs = rov_.pilot_inputs();
  r.thrust = rov_.thrusters().thrust;
  outcome_ = end_condition();
  return r;
}

cv::Mat VehicleSimulator::render_view(std::uint32_t k) const {
  const RovState& s = rov_.state();
  CameraPose pose;
  pose.position_m = centre_m() + config_.camera_forward_m * Eigen::Vector3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0.0);
  pose.yaw_rad = s.yaw_rad;
  return renderer_.render(world_, pose, static_cast<int>(k), rov_.time_s()).bgr;
}

bool VehicleSimulator::receive_pilot_input(bool wait) {
  // Until pilot input arrived or the wait is over, then what is already queued; at most
  // max_datagrams_per_frame datagrams either way.
  bool got = false;
  const auto start = Clock::now();
  for (int i = 0; i < config_.max_datagrams_per_frame; ++i) {
    const double left = got || !wait ? 0.0 : run_.wait_s - seconds_since(start);
    auto frames = port_.receive(std::max(0.0, left));
    if (!frames) break;
    for (const link::Frame& f : *frames) got = rov_.on_frame(f) || got;
  }
  return got;
}

void VehicleSimulator::send_heartbeat() {
  const double t = rov_.time_s();
  if (t - last_heartbeat_s_ < 1.0 || port_.parsers().verified_senders().empty()) return;
  link::Heartbeat hb;
  hb.type = link::kMavTypeSubmarine;
  hb.autopilot = link::kMavAutopilotArdupilotmega;
  hb.base_mode = kMavModeFlagSafetyArmed | kMavModeFlagCustomModeEnabled;
  hb.custom_mode = kArduSubModeManual;
  hb.system_status = rov_.failsafe_active() ? kMavStateCritical : link::kMavStateActive;
  totals_.heartbeats_sent += port_.send_to_verified(hb);
  last_heartbeat_s_ = t;
}

void VehicleSimulator::advance_one_period() {
  const double h = config_.vehicle.dynamics.step_s;
  const double t_next = rov_.time_s() + 1.0 / config_.frame_rate_hz;
  while (rov_.time_s() + 0.5 * h <= t_next) {
    const Eigen::Vector3d before = centre_m();
    rov_.step();
    totals_.distance_m += (centre_m() - before).norm();
    totals_.min_clearance_m = std::min(totals_.min_clearance_m, world_.clearance_m(centre_m()) - config_.vehicle_radius_m);
    if (world_.collides(centre_m(), config_.vehicle_radius_m)) {
      totals_.collision_at_m = centre_m();
      totals_.collision_time_s = rov_.time_s();
      return;
    }
  }
}

bool VehicleSimulator::at_rest() const {
  const RovState& s = rov_.state();
  const double speed = std::sqrt(s.surge_mps * s.surge_mps + s.sway_mps * s.sway_mps + s.heave_mps * s.heave_mps);
  return speed < config_.rest_speed_mps && std::abs(s.yaw_rate_radps) < config_.rest_yaw_rate_radps;
}

VehicleOutcome VehicleSimulator::end_condition() const {
  if (totals_.collision_at_m) return VehicleOutcome::kCollision;
  if (distance_to_goal_m() <= config_.goal_radius_m) return VehicleOutcome::kGoal;
  const bool flown = rov_.pilot_inputs() > 0;
  const bool failsafe = flown && rov_.failsafe_active();
  if (failsafe && at_rest()) return VehicleOutcome::kFailsafe;
  if (!flown && !frames_.has_client() && frames_.stats().clients_accepted > 0) {
    return VehicleOutcome::kControllerDisconnected;
  }
  if (rov_.time_s() >= run_.duration_s) return failsafe ? VehicleOutcome::kFailsafe : VehicleOutcome::kTimeout;
  return VehicleOutcome::kRunning;
}

}  // namespace tidewatch::sim
