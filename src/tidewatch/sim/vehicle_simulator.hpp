#pragma once
// The simulated vehicle as a process on the network, like an ArduSub SITL (docs/vehicle_sim.md): the
// frame loop of `tidewatch sim vehicle`, one frame period per step():
//   1. render the camera view at the vehicle's pose;
//   2. read what MAVLink arrived meanwhile (MAVLink over UDP, VehiclePort: one parser per sender), so
//      the socket buffer has room for the answer;
//   3. serve the view to the controller (TCP, FrameServer) and wait (real time, at most wait_s) for its
//      pilot input -- lock-step; no waiting when the frame did not reach the controller, or once the
//      controller has gone quiet long enough to trip the vehicle's failsafe;
//   4. the vehicle's HEARTBEAT at 1 Hz of simulated time, only to senders that spoke valid MAVLink;
//   5. one frame period of dynamics with a collision check at every integration step.
// The run ends at a collision, at the goal, at duration_s, or as a failsafe: after pilot input had
// started, the failsafe is active (the controller stopped, froze, died or went away) and the vehicle
// has come to rest under neutral thrust -- like ArduSub, whose default failsafe action disarms. A
// controller that goes away before its first pilot input ends the run as a disconnect. A new controller
// may connect at any frame and takes over.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tidewatch/core/params.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/vehicle_port.hpp"
#include "tidewatch/sim/vehicle_scene.hpp"
#include "tidewatch/sim/rov_dynamics.hpp"
#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {

/// Everything `tidewatch sim vehicle` reads from -c / --set (`tidewatch config --dump sim_vehicle`).
struct VehicleSimulatorConfig : SimulatedVehicleScene {
  link::VehiclePortOptions link;       ///< keys link.*
  /// Datagrams read per frame at most, so a flood cannot hold the frame loop (the rest stay queued).
  int max_datagrams_per_frame = 4096;
  /// At rest, for the failsafe end of a run: speed (surge, sway, heave) and yaw rate below these.
  double rest_speed_mps = 0.01;
  double rest_yaw_rate_radps = 0.01;

  void describe(ParamList& list);
  void validate() const;
};

/// Settings of one run (command-line options, not configuration).
struct VehicleRunOptions {
  double duration_s = 120.0;  ///< simulated time limit
  double wait_s = 0.5;        ///< real time to wait per frame for the frame to be taken and for pilot input
};

enum class VehicleOutcome { kRunning, kCollision, kGoal, kTimeout, kFailsafe, kControllerDisconnected };
/// "running", "collision", "goal", "timeout", "failsafe", "controller_disconnected".
const char* to_string(VehicleOutcome outcome);

/// One frame period, as trajectory.csv writes it (the state after the period's dynamics).
struct VehicleFrameRecord {
  std::uint32_t frame = 0;
  double time_s = 0.0;
  RovState state;
  double clearance_m = 0.0;     ///< to the vehicle sphere
  bool failsafe = false;        ///< active at the end of the period
  Setpoints setpoints;          ///< last pilot input
  std::uint64_t pilot_inputs = 0;
  std::vector<double> thrust;   ///< normalised thruster commands applied in the last step
  bool served = false;          ///< the frame reached the controller
  bool input = false;           ///< pilot input arrived for this frame
};

/// Totals of a run so far.
struct VehicleRunTotals {
  std::uint64_t frames = 0;               ///< frame periods simulated
  std::uint64_t frames_without_input = 0;
  double distance_m = 0.0;
  double min_clearance_m = 0.0;
  std::optional<Eigen::Vector3d> collision_at_m;
  double collision_time_s = 0.0;
  std::uint64_t heartbeats_sent = 0;      ///< HEARTBEAT datagrams (one per verified sender and second)
};

class VehicleSimulator {
 public:
  /// `world`, `port` and `frames` must outlive the simulator. Throws ConfigError for a bad config.
  VehicleSimulator(const VehicleSimulatorConfig& config, const UnderwaterWorld& world, link::VehiclePort& port,
                   link::FrameServer& frames, const VehicleRunOptions& run);

  /// Simulates one frame period; nullopt once the run has ended (see outcome()).
  std::optional<VehicleFrameRecord> step();

  VehicleOutcome outcome() const { return outcome_; }
  const VehicleRunTotals& totals() const { return totals_; }
  const SimulatedRov& rov() const { return rov_; }
  Eigen::Vector3d centre_m() const;
  double distance_to_goal_m() const { return (centre_m() - world_.goal_m).norm(); }
  /// True when every thruster command of the last step is neutral (0).
  bool thrust_neutral() const;

 private:
  cv::Mat render_view(std::uint32_t k) const;
  bool receive_pilot_input(bool wait);
  void send_heartbeat();
  void advance_one_period();
  VehicleOutcome end_condition() const;
  bool at_rest() const;

  VehicleSimulatorConfig config_;
  const UnderwaterWorld& world_;
  link::VehiclePort& port_;
  link::FrameServer& frames_;
  VehicleRunOptions run_;
  UnderwaterRenderer renderer_;
  SimulatedRov rov_;
  VehicleRunTotals totals_;
  VehicleOutcome outcome_ = VehicleOutcome::kRunning;
  double last_heartbeat_s_ = -1e9;
  std::uint32_t next_frame_ = 0;
};

}  // namespace tidewatch::sim
