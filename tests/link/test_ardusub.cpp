#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tidewatch/link/ardusub.hpp"

namespace tidewatch::link {
namespace {

// Reference: ArduSub's convention written out directly.
int ref_axis(double u) {
  if (!std::isfinite(u)) u = 0;
  u = u < -1 ? -1 : (u > 1 ? 1 : u);
  return static_cast<int>(std::lround(1000.0 * u));
}
int ref_z(double u) {
  if (!std::isfinite(u)) u = 0;
  u = u < -1 ? -1 : (u > 1 ? 1 : u);
  return static_cast<int>(std::lround(500.0 + 500.0 * u));
}
int ref_pulse(double u) {
  if (!std::isfinite(u)) u = 0;
  u = u < -1 ? -1 : (u > 1 ? 1 : u);
  return static_cast<int>(std::lround(1500.0 + 400.0 * u));
}

TEST(ArduSubMapping, ManualControlOverAGrid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> values = {-3.0, -1.0, -0.8, -0.3337, -0.0004, 0.0, 0.0006, 0.25, 0.5, 0.999, 1.0, 1.7, nan, inf, -inf};
  for (double s : values) {
    for (double y : values) {
      for (double h : values) {
        const ManualControl m = manual_control_from_setpoints({s, y, h});
        ASSERT_EQ(m.x, ref_axis(s)) << s;
        ASSERT_EQ(m.y, 0);
        ASSERT_EQ(m.z, ref_z(h)) << h;
        ASSERT_EQ(m.r, ref_axis(y)) << y;
        ASSERT_EQ(m.buttons, 0);
        ASSERT_EQ(m.target, 1);
        ASSERT_GE(m.z, 0);
        ASSERT_LE(m.z, 1000);
      }
    }
  }
}

TEST(ArduSubMapping, NeutralCommands) {
  const ManualControl m = neutral_manual_control();
  EXPECT_EQ(m.x, 0);
  EXPECT_EQ(m.y, 0);
  EXPECT_EQ(m.z, 500);
  EXPECT_EQ(m.r, 0);
  const RcChannelsOverride rc = neutral_rc_override();
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(rc.chan_raw[static_cast<std::size_t>(ch)], 1500) << "channel " << ch + 1;
  EXPECT_EQ(rc.chan_raw[6], UINT16_MAX);  // 7, 8: ignore
  EXPECT_EQ(rc.chan_raw[7], UINT16_MAX);
  for (std::size_t ch = 8; ch < 18; ++ch) EXPECT_EQ(rc.chan_raw[ch], 0);  // 9-18: ignore
  EXPECT_EQ(rc.target_system, 1);
  EXPECT_EQ(rc.target_component, 1);
}

TEST(ArduSubMapping, RcOverrideChannels) {
  const std::vector<double> values = {-2.0, -1.0, -0.41, 0.0, 0.123, 0.9, 1.0, 5.0};
  for (double s : values) {
    for (double y : values) {
      for (double h : values) {
        const RcChannelsOverride rc = rc_override_from_setpoints({s, y, h});
        ASSERT_EQ(rc.chan_raw[0], 1500);  // pitch
        ASSERT_EQ(rc.chan_raw[1], 1500);  // roll
        ASSERT_EQ(rc.chan_raw[2], ref_pulse(h));  // throttle
        ASSERT_EQ(rc.chan_raw[3], ref_pulse(y));  // yaw
        ASSERT_EQ(rc.chan_raw[4], ref_pulse(s));  // forward
        ASSERT_EQ(rc.chan_raw[5], 1500);  // lateral
        ASSERT_GE(rc.chan_raw[2], 1100);
        ASSERT_LE(rc.chan_raw[2], 1900);
      }
    }
  }
}

TEST(ArduSubMapping, VehicleSideInverse) {
  for (double s = -1.0; s <= 1.0; s += 0.05) {
    for (double y = -1.0; y <= 1.0; y += 0.1) {
      for (double h = -1.0; h <= 1.0; h += 0.1) {
        const auto u = setpoints_from_manual_control(manual_control_from_setpoints({s, y, h}));
        ASSERT_NEAR(u.surge, s, 0.5e-3 + 1e-12);
        ASSERT_NEAR(u.yaw, y, 0.5e-3 + 1e-12);
        ASSERT_NEAR(u.heave, h, 1e-3 + 1e-12);
        const auto v = setpoints_from_rc_override(rc_override_from_setpoints({s, y, h}));
        ASSERT_NEAR(v.surge, s, 1.25e-3 + 1e-12);
        ASSERT_NEAR(v.yaw, y, 1.25e-3 + 1e-12);
        ASSERT_NEAR(v.heave, h, 1.25e-3 + 1e-12);
      }
    }
  }
}

TEST(ArduSubMapping, InvalidAxesAndIgnoredChannelsAreNeutral) {
  ManualControl m;
  m.x = ManualControl::kInvalidAxis;
  m.z = ManualControl::kInvalidAxis;
  m.r = 2000;  // out of range: clamped
  const auto u = setpoints_from_manual_control(m);
  EXPECT_EQ(u.surge, 0.0);
  EXPECT_EQ(u.heave, 0.0);
  EXPECT_EQ(u.yaw, 1.0);
  ManualControl below;
  below.z = 0;  // full down
  EXPECT_EQ(setpoints_from_manual_control(below).heave, -1.0);
  RcChannelsOverride rc;  // all "ignore"
  const auto v = setpoints_from_rc_override(rc);
  EXPECT_EQ(v.surge, 0.0);
  EXPECT_EQ(v.yaw, 0.0);
  EXPECT_EQ(v.heave, 0.0);
  rc.chan_raw[4] = 0;  // release
  EXPECT_EQ(setpoints_from_rc_override(rc).surge, 0.0);
}

}  // namespace
}  // namespace tidewatch::link
