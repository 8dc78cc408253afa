#pragma once
// The combined parameters of `tidewatch track` and `tidewatch eval`: the surface detector, the tracker
// and the evaluation protocol, keys `surface.*`, `tracking.*`, `eval.*`.
#include "tidewatch/core/params.hpp"
#include "tidewatch/eval/protocol.hpp"
#include "tidewatch/surface/config.hpp"
#include "tidewatch/tracking/config.hpp"

namespace tidewatch::eval {

/// Parameters of detection + tracking + evaluation, keys `surface.*`, `tracking.*`, `eval.*`.
struct SurfaceTrackingConfig {
  surface::SurfaceConfig surface;
  tracking::TrackerConfig tracking;
  EvalOptions eval = paper_protocol();

  void describe(ParamList& list);
  /// Throws ConfigError naming the field.
  void validate() const;
};

}  // namespace tidewatch::eval
