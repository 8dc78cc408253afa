// Tracker lifecycle (section 3.3), Eq. 1 gates, and the Kalman / ego-motion additions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "tidewatch/tracking/tracker.hpp"

namespace tidewatch::tracking {
namespace {

/// Depth profile shapes: Flat spreads the points evenly over +-1.5 m; Split puts them at the two ends.
enum class Shape { Flat, Split };

Detection det(double x, double z, Shape shape = Shape::Flat) {
  Detection d;
  d.centre_m = Eigen::Vector3d(x, 0.5, z);
  d.min_m = d.centre_m - Eigen::Vector3d(0.5, 0.5, 0.5);
  d.max_m = d.centre_m + Eigen::Vector3d(0.5, 0.5, 0.5);
  d.range_m = std::hypot(x, z);
  d.box_px = cv::Rect2d(100.0 * x + 300.0, 200.0, 40.0, 30.0);
  for (int i = 0; i < 60; ++i) {
    const double rel = shape == Shape::Flat ? -1.5 + 3.0 * i / 59.0 : (i % 2 ? 1.4 : -1.4);
    d.point_depths_m.push_back(static_cast<float>(z + rel));
  }
  return d;
}

TrackerConfig paper_config() { return TrackerConfig{}; }

TEST(Tracker, Stage3CreatesPotentialsWithFreshIds) {
  Tracker tr(paper_config());
  const TrackerStepResult r = tr.step({det(0, 10), det(5, 10)});
  EXPECT_EQ(r.created_potential, 2);
  EXPECT_EQ(r.assigned_to_tracked, 0);
  EXPECT_EQ(r.assigned_to_potential, 0);
  ASSERT_EQ(r.tracks.size(), 2u);
  EXPECT_EQ(r.tracks[0].id, 1);
  EXPECT_EQ(r.tracks[1].id, 2);
  for (const Track& t : r.tracks) {
    EXPECT_EQ(t.state, TrackState::Potential);
    EXPECT_EQ(t.hits, 1);
    EXPECT_EQ(t.age_frames, 1);
  }
  EXPECT_EQ(r.detection_track_ids, (std::vector<int>{1, 2}));
}

TEST(Tracker, Stage2IncrementsPotentialCounterAndPromotesExactlyAtN) {
  for (int n : {1, 2, 5, 7}) {
    TrackerConfig c = paper_config();
    c.promote_after = n;
    Tracker tr(c);
    for (int frame = 1; frame <= n + 2; ++frame) {
      const TrackerStepResult r = tr.step({det(0.05 * frame, 10)});
      ASSERT_EQ(r.tracks.size(), 1u);
      const Track& t = r.tracks[0];
      EXPECT_EQ(t.id, 1);
      EXPECT_EQ(t.hits, frame);
      if (frame < n) {
        EXPECT_EQ(t.state, TrackState::Potential) << "N=" << n << " frame " << frame;
        EXPECT_EQ(r.promoted, 0);
      } else {
        EXPECT_EQ(t.state, TrackState::Tracked) << "N=" << n << " frame " << frame;
        EXPECT_EQ(r.promoted, frame == n ? 1 : 0) << "N=" << n << " frame " << frame;
      }
      if (frame >= 2 && frame <= n) {
        EXPECT_EQ(r.assigned_to_potential, 1);
      }
      if (frame > n) {
        EXPECT_EQ(r.assigned_to_tracked, 1);
      }
    }
  }
}

TEST(Tracker, Stage4RemovesUnmatchedPotentialAndNeverReusesItsId) {
  Tracker tr(paper_config());
  tr.step({det(0, 10)});
  tr.step({det(0, 10)});
  const TrackerStepResult gap = tr.step(std::vector<Detection>{});
  EXPECT_EQ(gap.removed_potential_ids, std::vector<int>{1});
  EXPECT_TRUE(gap.tracks.empty());
  const TrackerStepResult again = tr.step({det(0, 10)});
  ASSERT_EQ(again.tracks.size(), 1u);
  EXPECT_EQ(again.tracks[0].id, 2);
  EXPECT_EQ(again.tracks[0].hits, 1);
}

TEST(Tracker, Stage1HasPriorityOverPotentials) {
  TrackerConfig c = paper_config();
  c.promote_after = 2;
  Tracker tr(c);
  tr.step({det(0, 10)});
  const TrackerStepResult promoted = tr.step({det(0, 10)});
  ASSERT_EQ(promoted.tracks[0].state, TrackState::Tracked);
  // A potential object appears 0.6 m to the right of the track.
  const TrackerStepResult p = tr.step({det(0, 10), det(0.6, 10)});
  EXPECT_EQ(p.assigned_to_tracked, 1);
  EXPECT_EQ(p.created_potential, 1);
  ASSERT_EQ(p.tracks.size(), 2u);
  const int potential_id = p.tracks[1].id;
  // One detection at 0.5 m, closer to the potential (0.1 m) than to the track (0.5 m): stage 1 takes it.
  const TrackerStepResult r = tr.step({det(0.5, 10)});
  EXPECT_EQ(r.assigned_to_tracked, 1);
  EXPECT_EQ(r.assigned_to_potential, 0);
  EXPECT_EQ(r.detection_track_ids, std::vector<int>{1});
  EXPECT_EQ(r.removed_potential_ids, std::vector<int>{potential_id});
}

TEST(Tracker, Stage4LostCounterAndDropAfter) {
  for (int drop : {1, 3, 5}) {
    TrackerConfig c = paper_config();
    c.promote_after = 1;
    c.drop_after = drop;
    Tracker tr(c);
    tr.step({det(0, 10)});
    for (int miss = 1; miss <= drop; ++miss) {
      const TrackerStepResult r = tr.step(std::vector<Detection>{});
      if (miss < drop) {
        ASSERT_EQ(r.tracks.size(), 1u);
        EXPECT_EQ(r.tracks[0].state, TrackState::Lost);
        EXPECT_EQ(r.tracks[0].misses, miss);
        EXPECT_TRUE(r.dropped_ids.empty());
        EXPECT_TRUE(r.confirmed().empty());
        EXPECT_EQ(r.confirmed(true).size(), 1u);
      } else {
        EXPECT_TRUE(r.tracks.empty()) << "drop_after " << drop;
        EXPECT_EQ(r.dropped_ids, std::vector<int>{1});
      }
    }
  }
}

TEST(Tracker, IdSurvivesShortOcclusionButNotALongOne) {
  TrackerConfig c = paper_config();  // promote 5, drop 5
  Tracker tr(c);
  for (int i = 0; i < 6; ++i) tr.step({det(0, 10)});
  for (int i = 0; i < c.drop_after - 1; ++i) tr.step(std::vector<Detection>{});
  TrackerStepResult back = tr.step({det(0.2, 10)});
  ASSERT_EQ(back.tracks.size(), 1u);
  EXPECT_EQ(back.tracks[0].id, 1);
  EXPECT_EQ(back.tracks[0].state, TrackState::Tracked);
  EXPECT_EQ(back.tracks[0].misses, 0);

  for (int i = 0; i < c.drop_after; ++i) tr.step(std::vector<Detection>{});
  back = tr.step({det(0.2, 10)});
  ASSERT_EQ(back.tracks.size(), 1u);
  EXPECT_EQ(back.tracks[0].id, 2);
  EXPECT_EQ(back.tracks[0].state, TrackState::Potential);
}

TEST(Tracker, IdsAreNeverReusedAndArePerInstance) {
  TrackerConfig c = paper_config();
  c.promote_after = 2;
  c.drop_after = 2;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-20.0, 20.0);
  std::bernoulli_distribution present(0.5);
  Tracker tr(c);
  std::set<int> retired;
  std::set<int> seen;
  for (int frame = 0; frame < 200; ++frame) {
    std::vector<Detection> d;
    for (int k = 0; k < 8; ++k) {
      if (present(rng)) d.push_back(det(5.0 * k - 20.0 + 0.1 * x(rng) / 20.0, 15.0));
    }
    if (frame % 7 == 0) d.push_back(det(x(rng), 30.0));
    const TrackerStepResult r = tr.step(d);
    for (const Track& t : r.tracks) {
      EXPECT_EQ(retired.count(t.id), 0u) << "id " << t.id << " reused at frame " << frame;
      seen.insert(t.id);
    }
    for (int id : r.dropped_ids) retired.insert(id);
    for (int id : r.removed_potential_ids) retired.insert(id);
  }
  EXPECT_GT(retired.size(), 20u);
  EXPECT_EQ(tr.next_id(), *seen.rbegin() + 1);
  Tracker other(c);
  EXPECT_EQ(other.step({det(0, 10)}).tracks[0].id, 1);
}

TEST(Tracker, DistanceGateIsInclusiveAtOneMetre) {
  Tracker tr(paper_config());
  tr.step({det(0, 10)});
  EXPECT_EQ(tr.step({det(1.0, 10)}).assigned_to_potential, 1);
  const TrackerStepResult far = tr.step({det(2.0 + 1e-6, 10)});
  EXPECT_EQ(far.assigned_to_potential, 0);
  EXPECT_EQ(far.created_potential, 1);
}

TEST(Tracker, FingerprintPicksTheSameShapeAndAlphaOneIgnoresIt) {
  for (double alpha : {1.0, 0.5}) {
    TrackerConfig c = paper_config();
    c.association.alpha = alpha;
    c.promote_after = 1;
    Tracker tr(c);
    tr.step({det(0, 10, Shape::Flat)});
    // Closer detection has the other shape; the farther one has the track's shape.
    const TrackerStepResult r = tr.step({det(0.3, 10, Shape::Split), det(0.6, 10, Shape::Flat)});
    const int expected_det = alpha == 1.0 ? 0 : 1;
    EXPECT_EQ(r.detection_track_ids[static_cast<std::size_t>(expected_det)], 1) << "alpha " << alpha;
    EXPECT_EQ(r.detection_track_ids[static_cast<std::size_t>(1 - expected_det)], 2) << "alpha " << alpha;
  }
}

TEST(Tracker, TrackCarriesTheAssignedDetection) {
  TrackerConfig c = paper_config();
  Tracker tr(c);
  const Detection d = det(1.0, 12.0, Shape::Split);
  const TrackerStepResult r = tr.step({d});
  const Track& t = r.tracks.at(0);
  EXPECT_EQ(t.centre_m, d.centre_m);
  EXPECT_EQ(t.min_m, d.min_m);
  EXPECT_EQ(t.max_m, d.max_m);
  EXPECT_DOUBLE_EQ(t.range_m, d.range_m);
  EXPECT_EQ(t.box_px, d.box_px);
  EXPECT_EQ(t.detection_index, 0);
  EXPECT_FALSE(t.has_velocity);
  const DepthFingerprint f = make_depth_fingerprint(d.point_depths_m, c.fingerprint);
  EXPECT_EQ(t.fingerprint.bins, f.bins);
}

TEST(Tracker, AssociationCostIsEquationOneWithGates) {
  DepthFingerprint p, q, far;
  p.bins = {0.36, 0.64};
  q.bins = {0.64, 0.36};  // H(p, q) = 0.2
  far.bins = {1.0, 0.0};  // H(q, far) = sqrt(1 - 0.8) = 0.447
  for (auto* f : {&p, &q, &far}) {
    f->bin_width_m = 1.0;
    f->range_m = 1.0;
    f->point_count = 5;
  }
  AssociationOptions o;
  o.gate_hellinger = 0.25;
  const Eigen::Vector3d a(0, 0, 10), b(0.6, 0, 10), c(0, 0, 11.2);
  EXPECT_NEAR(association_cost(a, p, b, q, o), 0.5 * 0.6 + 0.5 * 0.2, 1e-12);
  EXPECT_EQ(association_cost(a, p, c, p, o), CostMatrix::kForbidden);   // 1.2 m apart
  EXPECT_EQ(association_cost(a, q, b, far, o), CostMatrix::kForbidden);  // H 0.447 > 0.25
  o.alpha = 1.0;
  EXPECT_NEAR(association_cost(a, q, b, far, o), 0.6, 1e-12);  // Hellinger gate off
  o.alpha = 0.0;
  EXPECT_NEAR(association_cost(a, p, b, q, o), 0.2, 1e-12);
}

TEST(Tracker, ConfigIsValidated) {
  TrackerConfig c;
  c.association.alpha = 1.5;
  EXPECT_THROW(Tracker{c}, ConfigError);
  c = TrackerConfig{};
  c.solver = "auction";
  EXPECT_THROW(Tracker{c}, ConfigError);
  c = TrackerConfig{};
  c.fingerprint.bin_width_m = 0.0;
  EXPECT_THROW(Tracker{c}, ConfigError);
  c = TrackerConfig{};
  c.promote_after = 0;
  EXPECT_THROW(Tracker{c}, ConfigError);
  // Every key is reachable by name, and ranges are checked by the reflection layer.
  c = TrackerConfig{};
  ParamList list = describe(c);
  list.set("association.alpha", "1");
  list.set("kalman.enabled", "true");
  list.set("solver", "greedy");
  EXPECT_DOUBLE_EQ(c.association.alpha, 1.0);
  EXPECT_TRUE(c.kalman.enabled);
  EXPECT_EQ(c.solver, "greedy");
  EXPECT_THROW(list.set("drop_after", "0"), ConfigError);
  Detection bad = det(0, 10);
  bad.centre_m.x() = std::nan("");
  Tracker tr(TrackerConfig{});
  EXPECT_THROW(tr.step({bad}), std::invalid_argument);
}

TEST(Tracker, GreedySolverIsSelectable) {
  // Tracks at x = 0 and 0.9; detections at 0.8 and 1.7. Hungarian keeps both tracks
  // (1 -> 0.8 and 2 -> 1.7, 0.8 m each); greedy takes the 0.1 m pair (2 -> 0.8) first, and track 1
  // cannot reach 1.7 (beyond the gate), so that detection starts a new object.
  for (const std::string solver : {"hungarian", "greedy"}) {
    TrackerConfig c;
    c.solver = solver;
    c.promote_after = 1;
    c.association.alpha = 1.0;
    Tracker tr(c);
    tr.step({det(0, 10), det(0.9, 10)});
    const TrackerStepResult r = tr.step({det(0.8, 10), det(1.7, 10)});
    if (solver == "hungarian") {
      EXPECT_EQ(r.detection_track_ids, (std::vector<int>{1, 2}));
    } else {
      EXPECT_EQ(r.detection_track_ids, (std::vector<int>{2, 3}));
    }
  }
}

// ---- additions beyond the paper ----

/// Constant-velocity target along X at `speed` m/frame with uniform noise; returns how many ids
/// were ever confirmed and the mean error of the confirmed centre to the true position.
struct RunStats {
  std::set<int> confirmed_ids;
  double mean_error_m = 0.0;
};

RunStats run_moving_target(bool kalman, std::uint32_t seed) {
  TrackerConfig c;
  c.promote_after = 3;
  c.kalman.enabled = kalman;
  c.kalman.frame_dt_s = 0.1;
  c.kalman.measurement_noise_m = 0.15;
  c.kalman.accel_noise_mps2 = 0.5;
  Tracker tr(c);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-0.2, 0.2);
  RunStats s;
  double err = 0.0;
  int n = 0;
  const double speed = 0.85;  // m per frame: 8.5 m/s
  for (int frame = 0; frame < 80; ++frame) {
    const double x_true = -30.0 + speed * frame;
    // The first three frames are clean so that a track can start; then the detections are noisy.
    const double x = x_true + (frame < 3 ? 0.0 : noise(rng));
    const TrackerStepResult r = tr.step({det(x, 20.0)});
    for (const Track& t : r.confirmed()) {
      s.confirmed_ids.insert(t.id);
      err += std::abs(t.centre_m.x() - x_true);
      ++n;
    }
  }
  s.mean_error_m = n ? err / n : 1e9;
  return s;
}

TEST(Tracker, KalmanFollowsAConstantVelocityTargetBetter) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const RunStats with = run_moving_target(true, seed);
    const RunStats without = run_moving_target(false, seed);
    EXPECT_EQ(with.confirmed_ids.size(), 1u) << "seed " << seed;
    EXPECT_GT(without.confirmed_ids.size(), 1u) << "seed " << seed;
    EXPECT_LT(with.mean_error_m, 0.2) << "seed " << seed;
  }
}

TEST(Tracker, KalmanReportsVelocity) {
  TrackerConfig c;
  c.promote_after = 1;
  c.kalman.enabled = true;
  Tracker tr(c);
  TrackerStepResult r;
  for (int frame = 0; frame < 30; ++frame) {
    FrameInput f;
    f.detections = {det(0.0, 10.0 + 0.2 * frame)};
    f.timestamp_s = 0.2 * frame;  // 1 m/s along Z
    r = tr.step(f);
  }
  ASSERT_EQ(r.tracks.size(), 1u);
  EXPECT_TRUE(r.tracks[0].has_velocity);
  EXPECT_NEAR(r.tracks[0].velocity_mps.z(), 1.0, 0.05);
  EXPECT_NEAR(r.tracks[0].velocity_mps.x(), 0.0, 0.05);
  EXPECT_NEAR(r.dt_s, 0.2, 1e-12);
}

TEST(Tracker, EgoMotionKeepsAssociationThroughATurn) {
  const double deg = 3.14159265358979323846 / 180.0;
  for (bool compensate : {false, true}) {
    TrackerConfig c;
    c.promote_after = 2;
    c.ego_motion.enabled = compensate;
    Tracker tr(c);
    std::set<int> ids;
    double last_error = 0.0;
    for (int frame = 0; frame < 12; ++frame) {
      // The vessel turns right by 8 degrees per frame; a buoy 10 m ahead of the start moves left
      // in the camera by ~1.4 m per frame, beyond the 1 m gate.
      const double yaw = 8.0 * deg * frame;
      FrameInput f;
      f.detections = {det(-10.0 * std::sin(yaw), 10.0 * std::cos(yaw))};
      f.yaw_rad = yaw;
      const TrackerStepResult r = tr.step(f);
      for (const Track& t : r.tracks) ids.insert(t.id);
      if (compensate && frame > 0) {
        EXPECT_NEAR(r.yaw_change_rad, 8.0 * deg, 1e-12);
      }
      last_error = (r.tracks.at(0).centre_m - f.detections[0].centre_m).norm();
    }
    if (compensate) {
      EXPECT_EQ(ids.size(), 1u);
    } else {
      EXPECT_EQ(ids.size(), 12u);
    }
    EXPECT_LT(last_error, 1e-9);
  }
}

TEST(Tracker, EgoMotionWrapsTheYawDifference) {
  TrackerConfig c;
  c.promote_after = 1;
  c.ego_motion.enabled = true;
  Tracker tr(c);
  const double pi = 3.14159265358979323846;
  FrameInput a;
  a.detections = {det(0.0, 10.0)};
  a.yaw_rad = pi - 0.01;
  tr.step(a);
  FrameInput b;
  b.detections = {det(-10.0 * std::sin(0.02), 10.0 * std::cos(0.02))};
  b.yaw_rad = -pi + 0.01;  // +0.02 rad across the wrap
  const TrackerStepResult r = tr.step(b);
  EXPECT_NEAR(r.yaw_change_rad, 0.02, 1e-9);
  EXPECT_EQ(r.assigned_to_tracked, 1);
  EXPECT_LT(r.tracks[0].centre_m.x() - b.detections[0].centre_m.x(), 1e-9);
}

}  // namespace
}  // namespace tidewatch::tracking
