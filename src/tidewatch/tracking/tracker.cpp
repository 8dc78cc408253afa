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

void Tracker::check_detections(const std::vector<Detection>& detections) {
  for (std::size_t k = 0; k < detections.size(); ++k) {
    if (!detections[k].centre_m.allFinite()) {
      throw std::invalid_argument("Tracker::step: detection " + std::to_string(k) + " has a non-finite centre");
    }
  }
}

double Tracker::advance_time(const std::optional<double>& timestamp_s) {
  double dt = config_.kalman.frame_dt_s;
  if (timestamp_s && last_timestamp_s_ && *timestamp_s > *last_timestamp_s_) dt = *timestamp_s - *last_timestamp_s_;
  if (timestamp_s) last_timestamp_s_ = timestamp_s;
  return dt;
}

double Tracker::compensate_ego_motion(const std::optional<double>& yaw_rad) {
  if (!yaw_rad) return 0.0;
  double change = 0.0;
  if (config_.ego_motion.enabled && last_yaw_rad_) {
    change = wrap_angle(*yaw_rad - *last_yaw_rad_);
    rotate_objects(change);
  }
  last_yaw_rad_ = yaw_rad;
  return change;
}

void Tracker::predict(double dt_s) {
  for (auto* list : {&tracked_, &potential_}) {
    for (Object& o : *list) {
      Track& t = o.track;
      ++t.age_frames;
      t.detection_index = -1;
      if (o.kalman) {
        o.kalman->predict(dt_s);
        const Eigen::Vector2d xz = o.kalman->position_m();
        t.centre_m.x() = xz.x();
        t.centre_m.z() = xz.y();
        t.min_m = t.centre_m + o.min_offset_m;
        t.max_m = t.centre_m + o.max_offset_m;
      }
    }
  }
}

std::vector<Tracker::Prepared> Tracker::prepare(const std::vector<Detection>& detections) const {
  std::vector<Prepared> prepared(detections.size());
  for (std::size_t k = 0; k < detections.size(); ++k) {
    prepared[k].detection = &detections[k];
    prepared[k].fingerprint = make_depth_fingerprint(detections[k].point_depths_m, config_.fingerprint);
    prepared[k].sqrt_bins = sqrt_of(prepared[k].fingerprint.bins);
  }
  return prepared;
}

std::vector<char> Tracker::associate_and_update(std::vector<Object>& objects, const std::vector<Prepared>& detections,
                                                std::vector<char>& used, int* assigned) const {
  std::vector<int> remaining;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    if (!used[k]) remaining.push_back(static_cast<int>(k));
  }
  std::vector<char> matched(objects.size(), 0);
  const AssignmentResult a = solver_->solve(costs(objects, detections, remaining));
  for (std::size_t r = 0; r < objects.size(); ++r) {
    const int col = a.col_for_row[r];
    if (col < 0) continue;
    const int det = remaining[static_cast<std::size_t>(col)];
    assign_detection(objects[r], detections[static_cast<std::size_t>(det)], det, true);
    matched[r] = 1;
    used[static_cast<std::size_t>(det)] = 1;
    ++*assigned;
  }
  return matched;
}

std::vector<Tracker::Object> Tracker::birth(const std::vector<Prepared>& detections, std::vector<char>& used,
                                            int* created_count) {
  std::vector<Object> created;
  for (std::size_t k = 0; k < detections.size(); ++k) {
    if (used[k]) continue;
    created.push_back(new_object(detections[k], static_cast<int>(k)));
    used[k] = 1;
    ++*created_count;
  }
  return created;
}

void Tracker::retire(const std::vector<char>& tracked_matched, const std::vector<char>& potential_matched,
                     std::vector<Object> created, TrackerStepResult& out) {
  // Lost counter up for unassigned tracked objects; removed at drop_after.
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
  // Unmatched potentials removed; matched and new ones promoted at promote_after hits.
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
}

void Tracker::report(std::size_t detections, TrackerStepResult& out) const {
  out.detection_track_ids.assign(detections, -1);
  for (auto* list : {&tracked_, &potential_}) {
    for (const Object& o : *list) {
      out.tracks.push_back(o.track);
      if (o.track.detection_index >= 0) {
        out.detection_track_ids[static_cast<std::size_t>(o.track.detection_index)] = o.track.id;
      }
    }
  }
  std::sort(out.tracks.begin(), out.tracks.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
}

TrackerStepResult Tracker::step(const FrameInput& frame) {
  TrackerStepResult out;
  out.frame_index = frame_index_++;
  check_detections(frame.detections);  // before touching any state

  // Predict: the time step, the previous objects moved into this camera frame (IMU yaw) and, with the
  // Kalman filter, to where they should be now (else they stay at their last position, as in the paper).
  out.dt_s = advance_time(frame.timestamp_s);
  out.yaw_change_rad = compensate_ego_motion(frame.yaw_rad);
  predict(out.dt_s);

  const std::vector<Prepared> detections = prepare(frame.detections);
  std::vector<char> used(detections.size(), 0);
  // 1. Associate detections with tracked objects and update those.
  const std::vector<char> tracked_matched = associate_and_update(tracked_, detections, used, &out.assigned_to_tracked);
  // 2. Associate the remaining detections with potential objects (their hit counter goes up).
  const std::vector<char> potential_matched =
      associate_and_update(potential_, detections, used, &out.assigned_to_potential);
  // 3. Birth: new potential objects from the detections still unassigned.
  std::vector<Object> created = birth(detections, used, &out.created_potential);
  // 4. Retire: lost counters up, dropped at drop_after; unmatched potentials removed; promotions.
  retire(tracked_matched, potential_matched, std::move(created), out);

  report(frame.detections.size(), out);
  return out;
}

}  // namespace tidewatch::tracking
