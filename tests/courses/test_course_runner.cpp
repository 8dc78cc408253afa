// The in-process closed-loop runner of the course benchmark (courses/course_runner, courses/course_controllers).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tidewatch/baseline/training.hpp"
#include "tidewatch/courses/course_controllers.hpp"
#include "tidewatch/courses/course_runner.hpp"

namespace tidewatch::courses {
namespace {

/// A very low resolution setup: 64x36 frames, short courses.
ClosedLoopConfig tiny_config() {
  ClosedLoopConfig c;
  c.render.width_px = 64;
  c.render.height_px = 36;
  c.render.particles = false;  // at 64x36 marine snow blobs dominate the brightest dark-channel pixels (A)
  c.course.length_m = 12.0;
  c.course.half_width_m = 3.0;
  c.course.gap_width_m = 2.0;
  c.course.walls_with_gaps = 1;
  c.course.dead_ends = 0;
  c.duration_s = 30.0;
  return c;
}

underwater::UnderwaterConfig tiny_udcp() {
  underwater::UnderwaterConfig u;
  u.frame.width_px = 64;
  u.frame.height_px = 36;
  return u;
}

std::vector<ControllerFactory> udcp_and_straight() {
  const underwater::UnderwaterConfig u = tiny_udcp();
  return {{"udcp", [u]() { return make_udcp_controller(u); }},
          {"straight", []() { return make_straight_controller(1.0); }}};
}

void expect_same(const std::vector<CourseRun>& a, const std::vector<CourseRun>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const FlightResult& fa = a[i].flight;
    const FlightResult& fb = b[i].flight;
    EXPECT_EQ(a[i].scene, b[i].scene) << what;
    EXPECT_EQ(a[i].method, b[i].method) << what;
    EXPECT_EQ(fa.outcome, fb.outcome) << what << " job " << i;
    EXPECT_EQ(fa.frames, fb.frames) << what << " job " << i;
    EXPECT_EQ(fa.distance_m, fb.distance_m) << what << " job " << i;
    EXPECT_EQ(fa.min_clearance_m, fb.min_clearance_m) << what << " job " << i;
    EXPECT_EQ(fa.fallback_frames, fb.fallback_frames) << what << " job " << i;
    ASSERT_EQ(fa.trajectory.size(), fb.trajectory.size()) << what << " job " << i;
    for (std::size_t k = 0; k < fa.trajectory.size(); ++k) {
      ASSERT_EQ(fa.trajectory[k].position_m, fb.trajectory[k].position_m) << what << " job " << i << " frame " << k;
      ASSERT_EQ(fa.trajectory[k].yaw_rad, fb.trajectory[k].yaw_rad) << what << " job " << i << " frame " << k;
    }
  }
}

TEST(CourseRunner, DeterministicTwiceAndWhateverTheThreadCount) {
  const ClosedLoopConfig config = tiny_config();
  const auto scenes = make_courses(7, 3, config.course);
  const auto methods = udcp_and_straight();
  const auto one = run_benchmark(scenes, methods, config, 1);
  const auto again = run_benchmark(scenes, methods, config, 1);
  const auto two = run_benchmark(scenes, methods, config, 2);
  expect_same(one, again, "1 thread twice");
  expect_same(one, two, "1 vs 2 threads");
  // The flights really flew somewhere (not a degenerate run that is trivially the same).
  for (const auto& r : one) {
    EXPECT_GT(r.flight.frames, 5);
    EXPECT_GT(r.flight.distance_m, 1.0);
  }
}

TEST(CourseRunner, StraightIntoAWallCollidesAtTheWall) {
  // A wall across the way at x = 5 (0.3 m thick half extent), nothing else; the vehicle goes straight.
  std::vector<Primitive> prims;
  prims.push_back(Primitive::box(Eigen::Vector3d(5.0, 0.0, -2.5), Eigen::Vector3d(0.3, 4.0, 3.0), 0.0,
                                 Eigen::Vector3d(0.05, 0.07, 0.09), "wall"));
  sim::Seabed seabed;
  seabed.z_m = -5.0;
  UnderwaterWorld world(prims, seabed, 0.0);
  world.start_m = Eigen::Vector3d(0.0, 0.0, -2.5);
  world.goal_m = Eigen::Vector3d(10.0, 0.0, -2.5);
  world.x_min_m = -1.0;
  world.x_max_m = 11.0;
  world.y_min_m = -4.0;
  world.y_max_m = 4.0;
  ClosedLoopConfig config = tiny_config();
  const UnderwaterRenderer renderer(config.render);
  auto straight = make_straight_controller(1.0);
  const FlightResult f = fly(world, renderer, *straight, config);
  ASSERT_EQ(f.outcome, FlightOutcome::kCollision);
  EXPECT_EQ(f.collision_with, "wall");
  // Contact when the sphere's front reaches the wall face at x = 4.7: centre at 4.7 - r.
  const double contact_x = 4.7 - config.vehicle_radius_m;
  EXPECT_NEAR(f.final_position_m.x(), contact_x, 0.01);
  EXPECT_NEAR(f.final_position_m.y(), 0.0, 1e-9);
  EXPECT_NEAR(f.distance_m, contact_x, 0.01);
  EXPECT_LE(f.min_clearance_m, 0.0);
  // One sample per frame at the frame rate.
  ASSERT_EQ(static_cast<int>(f.trajectory.size()), f.frames);
  EXPECT_NEAR(f.trajectory.front().time_s, 1.0 / config.frame_rate_hz, 1e-9);
}

TEST(CourseRunner, EmptyCourseIsCompletedByEveryMethodAndTheTableHasEveryRow) {
  ClosedLoopConfig config = tiny_config();
  config.course.walls_with_gaps = 0;
  config.course.dead_ends = 0;
  config.course.pillar_density_per_100m2 = 0.0;
  config.course.rock_density_per_100m2 = 0.0;
  const auto scenes = make_courses(3, 1, config.course);
  // Only the channel's side walls and back wall.
  for (const auto& p : scenes[0].world.primitives()) EXPECT_TRUE(p.label == "side_wall" || p.label == "back_wall") << p.label;

  // The superpixel baseline, trained on rendered views of other (non-empty) courses.
  baseline::SuperpixelConfig sp;
  sp.frame.width_px = 128;
  sp.frame.height_px = 72;
  sp.slic.region_size_px = 8;
  const UnderwaterRenderer renderer(config.render);
  const auto samples = course_training_samples(500, 8, tiny_config().course, renderer);
  ASSERT_EQ(samples.size(), 8u);
  const baseline::WaterModel model = baseline::train_water_model(samples, sp).model;
  auto methods = udcp_and_straight();
  const underwater::UnderwaterConfig u = tiny_udcp();
  methods.insert(methods.begin() + 1, ControllerFactory{"superpixel", [sp, model, u]() {
                                                          return make_superpixel_controller(sp, model, u);
                                                        }});
  const auto runs = run_benchmark(scenes, methods, config, 2);
  ASSERT_EQ(runs.size(), 3u);
  for (const auto& r : runs) {
    EXPECT_EQ(r.flight.outcome, FlightOutcome::kGoal) << methods[static_cast<std::size_t>(r.method)].name;
  }
  const auto summaries = summarise(runs, methods);
  ASSERT_EQ(summaries.size(), 3u);
  const std::string table = markdown_table(summaries);
  for (const auto& m : methods) {
    EXPECT_NE(table.find("| " + m.name + " | 1 | 100.0 % | 100.0 % |"), std::string::npos) << table;
  }
  // Header + separator + one row per method.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 2 + 3);
}

TEST(CourseRunner, SummaryCountsOutcomesAndDistances) {
  // Hand-made runs: the summary against counting by hand.
  std::vector<ControllerFactory> methods{{"a", nullptr}, {"b", nullptr}};
  std::vector<CourseRun> runs(4);
  runs[0] = {0, 0, {}};
  runs[0].flight.outcome = FlightOutcome::kGoal;
  runs[0].flight.distance_m = 10.0;
  runs[0].flight.min_clearance_m = 0.4;
  runs[0].flight.frames = 100;
  runs[0].flight.processing_ms_total = 200.0;
  runs[1] = {0, 1, {}};
  runs[1].flight.outcome = FlightOutcome::kCollision;
  runs[1].flight.distance_m = 4.0;
  runs[1].flight.frames = 50;
  runs[2] = {1, 0, {}};
  runs[2].flight.outcome = FlightOutcome::kTimeout;
  runs[2].flight.distance_m = 6.0;
  runs[2].flight.min_clearance_m = 0.2;
  runs[2].flight.frames = 100;
  runs[2].flight.processing_ms_total = 600.0;
  runs[2].flight.fallback_frames = 50;
  runs[3] = {1, 1, {}};
  runs[3].flight.outcome = FlightOutcome::kCollision;
  runs[3].flight.distance_m = 8.0;
  runs[3].flight.frames = 70;
  const auto s = summarise(runs, methods);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].goal, 1);
  EXPECT_EQ(s[0].timeout, 1);
  EXPECT_DOUBLE_EQ(s[0].collision_free_share, 1.0);
  EXPECT_DOUBLE_EQ(s[0].mean_min_clearance_m, 0.3);
  EXPECT_DOUBLE_EQ(s[0].worst_min_clearance_m, 0.2);
  EXPECT_DOUBLE_EQ(s[0].mean_processing_ms, 4.0);
  EXPECT_DOUBLE_EQ(s[0].control_rate_hz, 250.0);
  EXPECT_DOUBLE_EQ(s[0].fallback_share, 0.25);
  EXPECT_TRUE(std::isinf(s[0].distance_per_collision_m));
  EXPECT_EQ(s[1].collision, 2);
  EXPECT_DOUBLE_EQ(s[1].collision_free_share, 0.0);
  EXPECT_DOUBLE_EQ(s[1].mean_distance_to_collision_m, 6.0);
  EXPECT_DOUBLE_EQ(s[1].distance_per_collision_m, 6.0);
  EXPECT_TRUE(std::isnan(s[1].mean_min_clearance_m));
  // Only scene 1.
  const auto only1 = summarise(runs, methods, [](int scene) { return scene == 1; });
  EXPECT_EQ(only1[0].flights, 1);
  EXPECT_EQ(only1[0].timeout, 1);
}

}  // namespace
}  // namespace tidewatch::courses
