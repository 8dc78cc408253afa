#include "tidewatch/sim/underwater_stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace tidewatch::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::uint64_t chunk_seed(int seed, long chunk) {
  std::uint64_t z = static_cast<std::uint64_t>(seed) * 0x100000001B3ULL + static_cast<std::uint64_t>(chunk) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

SyntheticUnderwaterStream::SyntheticUnderwaterStream(const UnderwaterSimConfig& config)
    : config_(config), renderer_(config) {
  path_ = config_.field_options(0.0, 1.0).path;
}

CameraPose SyntheticUnderwaterStream::pose_at(double t) const {
  const double x = config_.speed_mps * t;
  CameraPose pose;
  pose.position_m = path_.at(x);
  const double sweep = config_.look_around_deg * kPi / 180.0 * std::sin(2.0 * kPi * t / config_.look_around_period_s);
  pose.yaw_rad = path_.heading_rad(x) + sweep;
  // A gentle nod and roll, as a hovering vehicle would have.
  pose.pitch_rad = path_.climb_rad(x) + 0.06 * std::sin(2.0 * kPi * t / 11.0 + 0.7);
  pose.roll_rad = 0.03 * std::sin(2.0 * kPi * t / 7.0);
  return pose;
}

void SyntheticUnderwaterStream::ensure_chunk(double x) {
  const double L = config_.chunk_length_m;
  const long chunk = static_cast<long>(std::floor(x / L));
  if (chunk == chunk_) return;
  // The world holds the chunk the camera is in and its neighbours, so every obstacle within the
  // render range (max_range_m) is present. Each chunk depends only on (seed, chunk index): the same
  // frame index always sees the same obstacles.
  const int reach = std::max(1, static_cast<int>(std::ceil(config_.max_range_m / L)));
  world_ = field(chunk * L - reach * L, (chunk + 1) * L + reach * L - 1e-9);
  chunk_ = chunk;
}

UnderwaterWorld SyntheticUnderwaterStream::field(double x_begin, double x_end) const {
  const double L = config_.chunk_length_m;
  const long k0 = static_cast<long>(std::floor(x_begin / L)), k1 = static_cast<long>(std::floor(x_end / L));
  std::vector<Primitive> prims;
  for (long k = k0; k <= k1; ++k) {
    const UnderwaterWorld part =
        UnderwaterWorld::random_field(chunk_seed(config_.seed, k), config_.field_options(k * L, (k + 1) * L));
    prims.insert(prims.end(), part.primitives().begin(), part.primitives().end());
  }
  Seabed seabed;
  seabed.enabled = config_.seabed;
  seabed.z_m = -config_.water_depth_m;
  UnderwaterWorld world(std::move(prims), seabed, 0.0);
  world.start_m = path_.at(k0 * L);
  world.goal_m = path_.at((k1 + 1) * L);
  world.x_min_m = k0 * L;
  world.x_max_m = (k1 + 1) * L;
  const RandomFieldOptions o = config_.field_options(0.0, 1.0);
  world.y_max_m = o.half_width_m + path_.amplitude_m + path_.amplitude2_m;
  world.y_min_m = -world.y_max_m;
  return world;
}

UnderwaterFrame SyntheticUnderwaterStream::frame(int index) {
  const double t = index / config_.frame_rate_hz;
  const CameraPose pose = pose_at(t);
  ensure_chunk(pose.position_m.x());
  return renderer_.render(world_, pose, index, t);
}

void SyntheticUnderwaterStream::seek(int index) {
  if (index < 0) throw std::invalid_argument("SyntheticUnderwaterStream::seek: index must be >= 0");
  next_index_ = first_index_ = index;
}

bool SyntheticUnderwaterStream::next(UnderwaterFrame& out) {
  if (config_.frames > 0 && next_index_ >= first_index_ + config_.frames) return false;
  out = frame(next_index_);
  ++next_index_;
  return true;
}

}  // namespace tidewatch::sim
