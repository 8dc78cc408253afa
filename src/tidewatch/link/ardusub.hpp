#pragma once
// The pipeline's setpoints u = (u_s, u_y, u_h) (paper 000, Eq. 9) as ArduSub pilot input, and back.
//
// MANUAL_CONTROL as ArduSub reads it (ArduSub joystick.cpp, transform_manual_control_to_rc_override):
//   x  forward      -1000..1000          = 1000 u_s
//   y  lateral      -1000..1000          = 0 (the 3-thruster vehicle has no lateral thruster)
//   z  vertical     0..1000, 500 neutral = 500 + 500 u_h   (above 500 = up)
//   r  yaw          -1000..1000          = 1000 u_y         (positive = yaw right, clockwise seen from above)
// RC_CHANNELS_OVERRIDE (ArduSub's channel map): 1 pitch, 2 roll, 3 throttle (vertical), 4 yaw,
// 5 forward, 6 lateral; 1100..1900 us, 1500 neutral; channels 7-8 "ignore" (UINT16_MAX), 9-18
// "ignore" (0). Each setpoint is clamped to [-1, 1] first; a non-finite one becomes 0.
#include <cstdint>

#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/core/control_types.hpp"

namespace tidewatch::link {

struct ArduSubMapping {
  std::uint8_t target_system = 1;     ///< SYSID_THISMAV of the vehicle (ArduSub default 1)
  std::uint8_t target_component = 1;  ///< MAV_COMP_ID_AUTOPILOT1 (RC_CHANNELS_OVERRIDE only)
  int rc_neutral_us = 1500;           ///< RC pulse at rest
  int rc_span_us = 400;               ///< pulse change at full deflection: 1500 +- 400 = 1100..1900
};

/// Clamps to [-1, 1]; NaN and infinities become 0 (neutral).
double clamp_unit(double v);

/// MANUAL_CONTROL carrying `u`.
ManualControl manual_control_from_setpoints(const Setpoints& u, const ArduSubMapping& mapping = {});
/// MANUAL_CONTROL with every axis at rest (x = y = r = 0, z = 500), no buttons.
ManualControl neutral_manual_control(const ArduSubMapping& mapping = {});

/// RC_CHANNELS_OVERRIDE carrying `u` on channels 1-6.
RcChannelsOverride rc_override_from_setpoints(const Setpoints& u, const ArduSubMapping& mapping = {});
RcChannelsOverride neutral_rc_override(const ArduSubMapping& mapping = {});

/// Vehicle side: MANUAL_CONTROL back to setpoints (x/1000, r/1000, (z-500)/500, clamped).
/// An axis marked invalid (INT16_MAX) counts as neutral. y (lateral) is not representable by the
/// 3-thruster vehicle and is ignored.
Setpoints setpoints_from_manual_control(const ManualControl& m);
/// Vehicle side: RC override channels 5 (forward), 4 (yaw), 3 (throttle) back to setpoints; a
/// channel that is "ignore" or "release" counts as neutral.
Setpoints setpoints_from_rc_override(const RcChannelsOverride& m, const ArduSubMapping& mapping = {});

}  // namespace tidewatch::link
