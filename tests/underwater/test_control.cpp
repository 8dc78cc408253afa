#include <gtest/gtest.h>

#include <cmath>

#include "tidewatch/underwater/control.hpp"

namespace tidewatch::underwater {
namespace {

TEST(ControlErrors, Equation8ByHand) {
  const cv::Size s(640, 360);
  const auto e = control_errors({480, 90}, 1.7, s);  // right and up of centre (320, 180)
  EXPECT_DOUBLE_EQ(e.e_x, 1.7);
  EXPECT_DOUBLE_EQ(e.e_y, (480.0 - 320.0) / 320.0);
  EXPECT_DOUBLE_EQ(e.e_z, -(90.0 - 180.0) / 180.0);
  const auto c = control_errors({320, 180}, 0.0, s);
  EXPECT_DOUBLE_EQ(c.e_y, 0.0);
  EXPECT_DOUBLE_EQ(c.e_z, 0.0);
  const auto nan = control_errors({320, 180}, std::nan(""), s);
  EXPECT_EQ(nan.e_x, 0.0);
}

TEST(PControl, Equation9) {
  ControlOptions o;
  o.kp_surge = 0.5;
  o.kp_yaw = 2.0;
  o.kp_heave = 0.25;
  const auto u = p_control({1.2, -0.5, 0.8}, o);
  EXPECT_DOUBLE_EQ(u.surge, 0.6);
  EXPECT_DOUBLE_EQ(u.yaw, -1.0);
  EXPECT_DOUBLE_EQ(u.heave, 0.2);
}

TEST(ThrusterMixer, OpenRovMixingAndPulseWidths) {
  ThrusterOptions t;  // defaults: left = s + y, right = s - y, vertical = h
  ThrusterMixer mixer(t);
  ASSERT_EQ(mixer.thruster_count(), 3u);
  const auto c = mixer.mix({0.3, 0.2, -0.5});
  EXPECT_NEAR(c.thrust[0], 0.5, 1e-12);
  EXPECT_NEAR(c.thrust[1], 0.1, 1e-12);
  EXPECT_NEAR(c.thrust[2], -0.5, 1e-12);
  EXPECT_FALSE(c.saturated);
  EXPECT_EQ(c.pwm_us[0], 1700);  // 1500 + 0.5 * 400
  EXPECT_EQ(c.pwm_us[1], 1540);
  EXPECT_EQ(c.pwm_us[2], 1300);
  const auto n = mixer.neutral();
  EXPECT_EQ(n.pwm_us, (std::vector<int>{1500, 1500, 1500}));
}

TEST(ThrusterMixer, SaturationKeepsDirection) {
  ThrusterMixer mixer(ThrusterOptions{});
  const auto c = mixer.mix({1.5, 0.5, 0.0});  // left 2.0, right 1.0 -> scaled by 1/2
  EXPECT_TRUE(c.saturated);
  EXPECT_NEAR(c.thrust[0], 1.0, 1e-12);
  EXPECT_NEAR(c.thrust[1], 0.5, 1e-12);
  EXPECT_EQ(c.pwm_us[0], 1900);
  const auto nan = mixer.mix({std::nan(""), 0.0, 0.0});
  for (double v : nan.thrust) EXPECT_TRUE(std::isfinite(v));
}

TEST(ThrusterMixer, CustomAllocationAndAsymmetricPulses) {
  ThrusterOptions t;
  t.allocation = {1, 0, 0, 0, 0, 1, 0.5, 0.5, 0, 0, 0, -1};  // four thrusters
  t.pwm_min_us = 1000;
  t.pwm_neutral_us = 1500;
  t.pwm_max_us = 1800;
  ThrusterMixer mixer(t);
  ASSERT_EQ(mixer.thruster_count(), 4u);
  const auto c = mixer.mix({0.4, 0.2, 0.5});
  EXPECT_NEAR(c.thrust[2], 0.3, 1e-12);
  EXPECT_NEAR(c.thrust[3], -0.5, 1e-12);
  EXPECT_EQ(c.pwm_us[0], 1620);  // 1500 + 0.4 * 300
  EXPECT_EQ(c.pwm_us[3], 1250);  // 1500 - 0.5 * 500
}

TEST(EscapeController, StableEscapeAveragesWithPreviousValid) {
  EscapeController ctl(ControlOptions{}, ThrusterOptions{});
  const cv::Size s(640, 360);
  const auto a = ctl.update_roi({100, 100}, 1.0, s);
  EXPECT_EQ(a.escape_px, cv::Point2d(100, 100));  // no previous yet
  const auto fb = ctl.update_no_roi(s);           // a fallback is not a valid point
  EXPECT_EQ(fb.source, EscapeSource::kUpwardFallback);
  EXPECT_EQ(fb.setpoints.surge, 0.0);
  EXPECT_GT(fb.setpoints.heave, 0.0);
  EXPECT_DOUBLE_EQ(fb.errors.e_z, 1.0);
  const auto b = ctl.update_roi({300, 200}, 1.0, s);
  EXPECT_EQ(b.escape_px, cv::Point2d(200, 150));
  EXPECT_EQ(b.raw_escape_px, cv::Point2d(300, 200));
  const auto n = ctl.neutral();
  EXPECT_EQ(n.source, EscapeSource::kNeutral);
  EXPECT_EQ(n.thrusters.pwm_us, (std::vector<int>{1500, 1500, 1500}));
}

}  // namespace
}  // namespace tidewatch::underwater
