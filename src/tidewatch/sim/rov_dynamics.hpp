#pragma once
// A 3-thruster OpenROV-like vehicle (surge, yaw, heave) for closed-loop simulation and its
// vehicle-side pilot input with ArduSub's pilot-input failsafe. See docs/vehicle_sim.md.
//
// Frames (the same as tidewatch::sim's UnderwaterWorld / CameraPose): world x forward, y left, z up
// (metres; the surface is z = surface_z_m, below it z < 0); yaw about +z, positive = turn left
// (counter-clockwise seen from above). Body: surge u forward, sway v left, heave w up, yaw rate r.
// Pitch and roll are held at 0: the vehicle is assumed passively stable in both (low centre of gravity,
// as the OpenROV and BlueROV2 are built), so only the horizontal-plane and vertical motions are modelled.
//
// Equations (Fossen's 3-DOF horizontal model with diagonal mass/added mass, plus decoupled heave):
//   (m + X_u') du/dt = F_u + (m + Y_v') v r - d1_u u - d2_u u|u|
//   (m + Y_v') dv/dt =     - (m + X_u') u r - d1_v v - d2_v v|v|
//   (m + Z_w') dw/dt = F_w + B              - d1_w w - d2_w w|w|
//   (I_z + N_r') dr/dt = N - (Y_v' - X_u') u v - d1_r r - d2_r r|r|
//   dx/dt = u cos(yaw) - v sin(yaw),  dy/dt = u sin(yaw) + v cos(yaw),  dz/dt = w,  dyaw/dt = r
// integrated with classical RK4 at a fixed step, thrust held constant over a step. At the surface the
// vehicle cannot rise further (z is clamped, upward w removed).
//
// Thrusters: thruster i with normalised command t_i in [-1, 1] pushes F_i = t_i max_forward_thrust_n
// (t_i >= 0) or t_i max_reverse_thrust_n (t_i < 0). The pipeline's allocation matrix is the thruster
// geometry: row i = (a_s, a_y, a_h) gives F_u += a_s F_i, N -= a_y yaw_arm_m F_i (a_y > 0 turns the
// vehicle right), F_w += a_h F_i. For the OpenROV default (left = u_s + u_y, right = u_s - u_y,
// vertical = u_h) this is exact: two horizontal thrusters yaw_arm_m either side of the centre line.
#include <cstdint>
#include <optional>
#include <vector>

#include "tidewatch/core/params.hpp"
#include "tidewatch/link/ardusub.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/core/control_types.hpp"
#include "tidewatch/core/thruster_mixer.hpp"

namespace tidewatch::sim {

/// Physical parameters. Defaults: an OpenROV 2.8-sized vehicle (about 2.6 kg, 30 x 20 x 15 cm) with
/// small hobby thrusters; the drag coefficients give a top speed of about 0.67 m/s forward and
/// about 1.4 rad/s yaw rate (see docs/vehicle_sim.md for the derivation).
struct RovParams {
  double mass_kg = 2.6;                    ///< m, in the water (neutrally buoyant)
  double added_mass_surge_kg = 1.3;        ///< X_u' (added mass along surge)
  double added_mass_sway_kg = 2.6;         ///< Y_v'
  double added_mass_heave_kg = 2.6;        ///< Z_w'
  double yaw_inertia_kg_m2 = 0.03;         ///< I_z
  double added_yaw_inertia_kg_m2 = 0.01;   ///< N_r'
  double linear_drag_surge_n_s_per_m = 4.0;      ///< d1_u
  double quadratic_drag_surge_n_s2_per_m2 = 12.0;  ///< d2_u
  double linear_drag_sway_n_s_per_m = 8.0;       ///< d1_v
  double quadratic_drag_sway_n_s2_per_m2 = 30.0;   ///< d2_v
  double linear_drag_heave_n_s_per_m = 5.0;      ///< d1_w
  double quadratic_drag_heave_n_s2_per_m2 = 20.0;  ///< d2_w
  double linear_drag_yaw_n_m_s = 0.1;            ///< d1_r, N m per rad/s
  double quadratic_drag_yaw_n_m_s2 = 0.3;        ///< d2_r, N m per (rad/s)^2
  double max_forward_thrust_n = 4.0;  ///< per thruster at command +1
  double max_reverse_thrust_n = 3.0;  ///< per thruster at command -1 (propellers push less in reverse)
  double yaw_arm_m = 0.1;             ///< lateral offset of the horizontal thrusters from the centre line
  double net_buoyancy_n = 0.0;        ///< B: buoyancy minus weight, > 0 floats up
  double surface_z_m = 0.0;           ///< world z of the water surface
  double step_s = 0.005;              ///< fixed integration step

  void describe(ParamList& list);
  /// Throws ConfigError naming the field when a mass, inertia or step is not positive.
  void validate() const;
};

/// Pose and body velocities (pitch = roll = 0 always).
struct RovState {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;         ///< wrapped to (-pi, pi]
  double surge_mps = 0.0;       ///< u
  double sway_mps = 0.0;        ///< v, positive = left
  double heave_mps = 0.0;       ///< w, positive = up
  double yaw_rate_radps = 0.0;  ///< r, positive = turning left
};

/// Generalised forces in the body frame.
struct BodyForces {
  double surge_n = 0.0;
  double heave_n = 0.0;
  double yaw_n_m = 0.0;  ///< positive = turns left
};

/// The rigid body and its thrusters.
class RovDynamics {
 public:
  /// `allocation` is the pipeline's row-major thrusters x [u_s, u_y, u_h] matrix (its geometry here).
  /// Throws ConfigError for bad parameters or an allocation size that is not a multiple of 3.
  RovDynamics(const RovParams& params, std::vector<double> allocation, const RovState& initial = {});

  /// Forces produced by normalised thruster commands (each clamped to [-1, 1], non-finite = 0).
  BodyForces forces(const std::vector<double>& thrust) const;
  /// Holds these thruster commands until changed; throws std::invalid_argument on a size mismatch.
  void set_thrust(const std::vector<double>& thrust);
  /// One fixed step of params.step_s.
  void step();
  /// Steps until time_s() reaches t_s (never past it by more than one step; no-op if already there).
  void advance_to(double t_s);

  const RovState& state() const { return state_; }
  void set_state(const RovState& s) { state_ = s; }
  double time_s() const { return static_cast<double>(steps_) * params_.step_s; }
  std::uint64_t steps() const { return steps_; }
  const RovParams& params() const { return params_; }
  std::size_t thruster_count() const { return allocation_.size() / 3; }
  const std::vector<double>& thrust() const { return thrust_; }

 private:
  RovParams params_;
  std::vector<double> allocation_;
  std::vector<double> thrust_;
  BodyForces forces_;
  RovState state_;
  std::uint64_t steps_ = 0;
};

/// Everything `tidewatch sim vehicle` needs for the vehicle itself.
struct SimulatedRovConfig {
  RovParams dynamics;
  /// Mixing on the vehicle: the same allocation matrix and ESC pulses as the pipeline's config
  /// (the underwater pipeline's thrusters.*), so the vehicle turns MANUAL_CONTROL into thrust exactly as the pipeline
  /// would have mixed its setpoints.
  ThrusterOptions thrusters;
  /// Pilot-input failsafe: when no MANUAL_CONTROL (or RC override) arrived for longer than this, every
  /// thruster goes to neutral and the vehicle coasts to rest. ArduSub: FS_PILOT_TIMEOUT, default 3.0 s
  /// (range 0.1-3.0), action FS_PILOT_INPUT, default disarm.
  double failsafe_timeout_s = 3.0;
  link::ArduSubMapping mapping;  ///< RC pulse mapping for RC_CHANNELS_OVERRIDE input
  int system_id = 1;  ///< this vehicle's MAVLink system id (ArduSub SYSID_THISMAV default 1)

  void describe(ParamList& list);
  void validate() const;
};

/// The vehicle: dynamics + pilot input decoded from MAVLink + failsafe, on the vehicle's own clock
/// (time_s(), advanced in fixed steps).
class SimulatedRov {
 public:
  explicit SimulatedRov(const SimulatedRovConfig& config, const RovState& initial = {});

  /// Pilot input received now (at time_s()). MANUAL_CONTROL / RC_CHANNELS_OVERRIDE frames addressed
  /// to another system id (not 0 = broadcast, not config.system_id) are ignored.
  void on_manual_control(const link::ManualControl& m);
  void on_rc_override(const link::RcChannelsOverride& m);
  /// Dispatches a received frame; returns true if it was pilot input for this vehicle.
  bool on_frame(const link::Frame& frame);

  /// One fixed step: evaluates the failsafe, mixes, integrates.
  void step();
  void advance_to(double t_s);

  double time_s() const { return dynamics_.time_s(); }
  const RovState& state() const { return dynamics_.state(); }
  const RovDynamics& dynamics() const { return dynamics_; }
  /// True before the first pilot input and whenever the last one is older than the timeout.
  bool failsafe_active() const;
  std::uint64_t failsafe_trips() const { return failsafe_trips_; }  ///< inactive -> active transitions
  /// Vehicle time of the step that last went into the failsafe after pilot input (none before a trip).
  std::optional<double> last_failsafe_trip_s() const { return last_trip_s_; }
  /// Vehicle time of the last pilot input (none before the first).
  std::optional<double> last_input_s() const { return had_input_ ? std::optional<double>(last_input_s_) : std::nullopt; }
  std::uint64_t pilot_inputs() const { return pilot_inputs_; }
  const Setpoints& setpoints() const { return setpoints_; }  ///< last pilot input
  const ThrusterCommand& thrusters() const { return command_; }  ///< applied in the last step

 private:
  void accept(const Setpoints& u);

  SimulatedRovConfig config_;
  ThrusterMixer mixer_;
  RovDynamics dynamics_;
  Setpoints setpoints_;
  ThrusterCommand command_;
  double last_input_s_ = 0.0;
  bool had_input_ = false;
  bool was_failsafe_ = true;
  std::uint64_t failsafe_trips_ = 0;
  std::optional<double> last_trip_s_;
  std::uint64_t pilot_inputs_ = 0;
};

}  // namespace tidewatch::sim
