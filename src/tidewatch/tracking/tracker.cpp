#include "tidewatch/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tidewatch::tracking {

std::string to_string(TrackState state) {
  switch (state) {
    case TrackState::Potential:
      return "potential";
    case TrackState::Tracked:
      return "tracked";
    case TrackState::Lost:
      return "lost";
  }
  return "unknown";
}

std::vector<Track> TrackerStepResult::confirmed(bool include_lost) const {
  std::vector<Track> out;
  for (const Track& t : tracks) {
    if (t.state == TrackState::Tracked || (include_lost && t.state == TrackState::Lost)) out.push_back(t);
  }
  return out;
}

namespace {

std::vector<double> sqrt_of(const std::vector<double>& bins) {
  std::vector<double> s(bins.size());
  for (std::size_t i = 0; i < bins.size(); ++i) s[i] = std::sqrt(bins[i]);
  return s;
}

/// Eq. 2 on precomputed square roots; same conventions as hellinger_distance().
double hellinger_from_sqrt(const std::vector<double>& a, bool a_empty, const std::vector<double>& b, bool b_empty) {
  if (a_empty && b_empty) return 0.0;
  if (a_empty || b_empty) return 1.0;
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    s += d * d;
  }
  return std::min(1.0, std::sqrt(s) / std::sqrt(2.0));
}

/// Wraps an angle difference to (-pi, pi].
double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace

double association_cost(const Eigen::Vector3d& track_centre_m, const DepthFingerprint& track_fingerprint,
                        const Eigen::Vector3d& detection_centre_m, const DepthFingerprint& detection_fingerprint,
                        const AssociationOptions& options) {
  const double distance = (track_centre_m - detection_centre_m).norm();
  if (!(distance <= options.gate_distance_m)) return CostMatrix::kForbidden;
  if (options.alpha >= 1.0) return distance;
  const double h = hellinger_distance(track_fingerprint, detection_fingerprint);
  if (h > options.gate_hellinger) return CostMatrix::kForbidden;
  return options.alpha * distance + (1.0 - options.alpha) * h;
}

Tracker::Tracker(TrackerConfig config) : config_(std::move(config)) {
  config_.validate();
  solver_ = make_assignment_solver(config_.solver);
}

TrackerStepResult Tracker::step(const std::vector<Detection>& detections) {
  FrameInput frame;
  frame.detections = detections;
  return step(frame);
}

CostMatrix Tracker::costs(const std::vector<Object>& objects, const std::vector<Prepared>& detections,
                          const std::vector<int>& detection_indices) const {
  const AssociationOptions& a = config_.association;
  const bool use_fingerprint = a.alpha < 1.0;
  CostMatrix c(static_cast<int>(objects.size()), static_cast<int>(detection_indices.size()));
  for (std::size_t r = 0; r < objects.size(); ++r) {
    const Object& o = objects[r];
    for (std::size_t k = 0; k < detection_indices.size(); ++k) {
      const Prepared& p = detections[static_cast<std::size_t>(detection_indices[k])];
      const double distance = (o.track.centre_m - p.detection->centre_m).norm();
      if (!(distance <= a.gate_distance_m)) continue;  // stays forbidden
      double cost = distance;
      if (use_fingerprint) {
        const double h = hellinger_from_sqrt(o.sqrt_bins, o.track.fingerprint.empty(), p.sqrt_bins, p.fingerprint.empty());
        if (h > a.gate_hellinger) continue;
        cost = a.alpha * distance + (1.0 - a.alpha) * h;
      }
      c(static_cast<int>(r), static_cast<int>(k)) = cost;
    }
  }
  return c;
}

void Tracker::assign_detection(Object& object, const Prepared& p, int detection_index, bool update_filter) const {
  const Detection& d = *p.detection;
  Track& t = object.track;
  if (object.kalman) {
    if (update_filter) object.kalman->update(Eigen::Vector2d(d.centre_m.x(), d.centre_m.z()));
    const Eigen::Vector2d xz = object.kalman->position_m();
    t.centre_m = Eigen::Vector3d(xz.x(), d.centre_m.y(), xz.y());
    const Eigen::Vector2d v = object.kalman->velocity_mps();
    t.velocity_mps = Eigen::Vector3d(v.x(), 0.0, v.y());
  } else {
    t.centre_m = d.centre_m;
  }
  object.min_offset_m = d.min_m - d.centre_m;
  object.max_offset_m = d.max_m - d.centre_m;
  t.min_m = t.centre_m + object.min_offset_m;
  t.max_m = t.centre_m + object.max_offset_m;
  t.range_m = d.range_m;
  t.box_px = d.box_px;
  t.fingerprint = p.fingerprint;
  object.sqrt_bins = p.sqrt_bins;
  ++t.hits;
  t.misses = 0;
  t.detection_index = detection_index;
  if (t.state == TrackState::Lost) t.state = TrackState::Tracked;
}

Tracker::Object Tracker::new_object(const Prepared& p, int detection_index) {
  Object o;
  o.track.id = next_id_++;
  o.track.state = TrackState::Potential;
  o.track.age_frames = 1;
  o.track.has_velocity = config_.kalman.enabled;
  if (config_.kalman.enabled) {
    o.kalman.emplace(Eigen::Vector2d(p.detection->centre_m.x(), p.detection->centre_m.z()), config_.kalman);
  }
  // The filter was initialised at this detection: no update with the same measurement again.
  assign_detection(o, p, detection_index, /*update_filter=*/false);
  return o;
}

void Tracker::rotate_objects(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  for (auto* list : {&tracked_, &potential_}) {
    for (Object& o : *list) {
      Track& t = o.track;
      const double x = t.centre_m.x();
      const double z = t.centre_m.z();
      t.centre_m.x() = x * c - z * s;
      t.centre_m.z() = x * s + z * c;
      if (o.kalman) {
        o.kalman->rotate(angle_rad);
        const Eigen::Vector2d v = o.kalman->velocity_mps();
        t.velocity_mps = Eigen::Vector3d(v.x(), 0.0, v.y());
      }
      t.min_m = t.centre_m + o.min_offset_m;
      t.max_m = t.centre_m + o.max_offset_m;
    }
  }
}

TrackerStepResult Tracker::step(const FrameInput& frame) {
  TrackerStepResult out;
  out.frame_index = frame_index_++;

  // Check the input before touching any state.
  const std::size_t n_det = frame.detections.size();
  for (std::size_t k = 0; k < n_det; ++k) {
    if (!frame.detections[k].centre_m.allFinite()) {
      throw std::invalid_argument("Tracker::step: detection " + std::to_string(k) + " has a non-finite centre");
    }
  }

  // Time step for the prediction.
  double dt = config_.kalman.frame_dt_s;
  if (frame.timestamp_s && last_timestamp_s_ && *frame.timestamp_s > *last_timestamp_s_) {
    dt = *frame.timestamp_s - *last_timestamp_s_;
  }
  if (frame.timestamp_s) last_timestamp_s_ = frame.timestamp_s;
  out.dt_s = dt;

  // Ego-motion: express the previous frame's objects in the current camera frame.
  if (frame.yaw_rad) {
    if (config_.ego_motion.enabled && last_yaw_rad_) {
      out.yaw_change_rad = wrap_angle(*frame.yaw_rad - *last_yaw_rad_);
      rotate_objects(out.yaw_change_rad);
    }
    last_yaw_rad_ = frame.yaw_rad;
  }

  // Prediction (Kalman on) or last position (paper).
  for (auto* list : {&tracked_, &potential_}) {
    for (Object& o : *list) {
      Track& t = o.track;
      ++t.age_frames;
      t.detection_index = -1;
      if (o.kalman) {
        o.kalman->predict(dt);
        const Eigen::Vector2d xz = o.kalman->position_m();
        t.centre_m.x() = xz.x();
        t.centre_m.z() = xz.y();
        t.min_m = t.centre_m + o.min_offset_m;
        t.max_m = t.centre_m + o.max_offset_m;
      }
    }
  }

  std::vector<Prepared> prepared(n_det);
  for (std::size_t k = 0; k < n_det; ++k) {
    prepared[k].detection = &frame.detections[k];
    prepared[k].fingerprint = make_depth_fingerprint(frame.detections[k].point_depths_m, config_.fingerprint);
    prepared[k].sqrt_bins = sqrt_of(prepared[k].fingerprint.bins);
  }
  std::vector<char> used(n_det, 0);
  std::vector<int> remaining(n_det);
  for (std::size_t k = 0; k < n_det; ++k) remaining[k] = static_cast<int>(k);
  auto unused = [&]() {
    std::vector<int> r;
    for (std::size_t k = 0; k < n_det; ++k) {
      if (!used[k]) r.push_back(static_cast<int>(k));
    }
    return r;
  };

  // 1. New detections are assigned to previously tracked objects.
  std::vector<char> tracked_matched(tracked_.size(), 0);
  {
    const AssignmentResult a = solver_->solve(costs(tracked_, prepared, remaining));
    for (std::size_t r = 0; r < tracked_.size(); ++r) {
      const int col = a.col_for_row[r];
      if (col < 0) continue;
      const int det = remaining[static_cast<std::size_t>(col)];
      assign_detection(tracked_[r], prepared[static_cast<std::size_t>(det)], det, true);
      tracked_matched[r] = 1;
      used[static_cast<std::size_t>(det)] = 1;
      ++out.assigned_to_tracked;
    }
  }

  // 2. Remaining detections are assigned to potential objects; their counter is incremented.
  std::vector<char> potential_matched(potential_.size(), 0);
  remaining = unused();
  {
    const AssignmentResult a = solver_->solve(costs(potential_, prepared, remaining));
    for (std::size_t r = 0; r < potential_.size(); ++r) {
      const int col = a.col_for_row[r];
      if (col < 0) continue;
      const int det = remaining[static_cast<std::size_t>(col)];
      assign_detection(potential_[r], prepared[static_cast<std::size_t>(det)], det, true);
      potential_matched[r] = 1;
      used[static_cast<std::size_t>(det)] = 1;
      ++out.assigned_to_potential;
    }
  }

  // 3. New potential objects are created from the remaining detections.
  std::vector<Object> created;
  for (int det : unused()) {
    created.push_back(new_object(prepared[static_cast<std::size_t>(det)], det));
    used[static_cast<std::size_t>(det)] = 1;
    ++out.created_potential;
  }

  // 4. Lost counter up for unassigned tracked objects (removed at drop_after); unmatched potentials removed.
  std::vector<Object> kept_tracked;
  for (std::size_t r = 0; r < tracked_.size(); ++r) {
    Object& o = tracked_[r];
    if (!tracked_matched[r]) {
      ++o.track.misses;
      o.track.state = TrackState::Lost;
      if (o.track.misses >= config_.drop_after) {
        out.dropped_ids.push_back(o.track.id);
        continue;
      }
    }
    kept_tracked.push_back(std::move(o));
  }
  std::vector<Object> kept_potential;
  auto keep_or_promote = [&](Object&& o) {
    if (o.track.hits >= config_.promote_after) {
      o.track.state = TrackState::Tracked;
      ++out.promoted;
      kept_tracked.push_back(std::move(o));
    } else {
      kept_potential.push_back(std::move(o));
    }
  };
  for (std::size_t r = 0; r < potential_.size(); ++r) {
    if (!potential_matched[r]) {
      out.removed_potential_ids.push_back(potential_[r].track.id);
      continue;
    }
    keep_or_promote(std::move(potential_[r]));
  }
  for (Object& o : created) keep_or_promote(std::move(o));
  tracked_ = std::move(kept_tracked);
  potential_ = std::move(kept_potential);

  // Report.
  out.detection_track_ids.assign(n_det, -1);
  for (auto* list : {&tracked_, &potential_}) {
    for (const Object& o : *list) {
      out.tracks.push_back(o.track);
      if (o.track.detection_index >= 0) {
        out.detection_track_ids[static_cast<std::size_t>(o.track.detection_index)] = o.track.id;
      }
    }
  }
  std::sort(out.tracks.begin(), out.tracks.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  return out;
}

}  // namespace tidewatch::tracking
