#pragma once
// The built-in synthetic underwater video (`synthetic[:seed]`): a camera flying along a smooth path
// through UnderwaterWorld::random_field, endless (the field is regenerated in seeded chunks along +x),
// with per-frame ground truth. Frame i is at time i / frame_rate_hz and depends only on (config, i).
#include <cstdint>

#include "tidewatch/sim/underwater_renderer.hpp"
#include "tidewatch/sim/underwater_world.hpp"

namespace tidewatch::sim {

class SyntheticUnderwaterStream {
 public:
  explicit SyntheticUnderwaterStream(const UnderwaterSimConfig& config);

  /// Renders the next frame; false once config.frames frames were produced since the start or the last
  /// seek() (never when frames == 0).
  bool next(UnderwaterFrame& out);

  /// Makes the next call of next() return frame `index` (>= 0).
  void seek(int index);
  /// Camera pose at stream time t (position on the path at x = speed * t, heading plus look-around).
  CameraPose pose_at(double time_s) const;
  /// Renders frame `index` directly (same result as the index-th call of next()).
  UnderwaterFrame frame(int index);
  /// The field currently loaded (covers the chunks around the last rendered frame).
  const UnderwaterWorld& world() const { return world_; }
  /// The field of every chunk overlapping [x_begin_m, x_end_m] (e.g. for world.json of a whole sequence).
  UnderwaterWorld field(double x_begin_m, double x_end_m) const;
  const CorridorPath& path() const { return path_; }
  const UnderwaterSimConfig& config() const { return config_; }

 private:
  void ensure_chunk(double x_m);
  UnderwaterSimConfig config_;
  UnderwaterRenderer renderer_;
  CorridorPath path_;
  UnderwaterWorld world_;
  long chunk_ = -1000000;  ///< chunk index the world is centred on
  int next_index_ = 0;
  int first_index_ = 0;
};

}  // namespace tidewatch::sim
