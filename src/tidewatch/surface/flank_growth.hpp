#pragma once
// Widening obstacles over their flanks below the cut (not in the paper; stereo input only).
//
// Step 7 keeps the points higher than epsilon above the water; an obstacle is found from those. A low
// obstacle is then found from its top only: of a swimmer's head that rises 0.2 m, the cut at 0.12-0.15 m
// leaves a cap a third as wide as the head, and the image box, projected from the cap, is a third as
// wide as the head (docs/surface.md, "Flank growth"). The head's sides below the cut are matched, at the
// head's depth, and stand clearly above the water there; only the cut removed them.
//
// This stage reads them back from the disparity image. For each obstacle, columns beside its image box
// are walked outwards; in the box's rows a pixel is on the obstacle's flank when its point (Z = f b / d)
//   - lies within the obstacle's forward extent, grown by the support test's margin
//     (see_through_tolerance_m + 3 dz(Z), dz the depth spread at Z), and
//   - stands higher above the local water level than the clearance at the obstacle's range
//     (WaterClearance: max(min_height_m, height_noise_sigmas * sigma_h), sigma_h = h Z sigma_d / (f b)),
//     and no higher than the obstacle's top plus that clearance.
// A column with at least min_column_share of the box's rows on the flank (and 2 pixels) is the
// obstacle's; the walk goes on over at most max_gap_columns columns without, at most max_growth_m at the
// obstacle's range, and not into the box of a nearer obstacle. The side is the flank column
// fattening_px inside the last one found (the matcher's foreground fattening), and the lateral extents
// (plane and view frames) grow to its flank pixels' laterals. Heights and forward extents are not changed.
#include <opencv2/core.hpp>

#include <vector>

#include "tidewatch/surface/box_projection.hpp"
#include "tidewatch/surface/obstacles.hpp"
#include "tidewatch/surface/plane_frame.hpp"
#include "tidewatch/surface/unseen_base.hpp"
#include "tidewatch/surface/water_level.hpp"

namespace tidewatch::surface {

struct FlankOptions {
  bool enabled = true;              ///< run the stage (stereo input only)
  WaterClearance clearance;         ///< how far above the local water level a flank pixel stands
  double min_column_share = 0.2;    ///< share of the box's rows on the flank for a column to count, (0, 1]
  int max_gap_columns = 1;          ///< columns without that the walk crosses, [0, 1000]
  double max_growth_m = 1.0;        ///< the walk's length on each side at the obstacle's range, m, [0, 50]
  /// The side is taken this many matcher blocks inside the last flank column, [0, 0.5]. Block matching
  /// puts a surface's disparity on up to half a block beside it (foreground fattening); below the cut
  /// the water beside an obstacle lies at nearly its depth, so the fattened pixels mostly fail the
  /// height test, and a quarter block was best measured (open 1-24 F: 0 0.884, 2 px 0.892, 3 px 0.894,
  /// 4 px 0.893, half a block 0.889; docs/surface.md).
  double fattening_blocks = 0.25;
};

void validate(const FlankOptions& options);  ///< throws std::invalid_argument naming the field

/// What the stage needs of the frame besides the obstacles.
struct FlankInput {
  const MatchedMask* mask = nullptr;            ///< disparities, P1 and f b (f b = 0: nothing is done)
  const WaterLevelResult* water_level = nullptr;  ///< may be null (level 0)
  WaterLevelCut cut;                            ///< step 7's cut (epsilon(forward) + level): flank pixels lie below it
  double height_spread_per_m = 0.0;             ///< h sigma_d / (f b), WaterClearance::clearance_m's
  double depth_spread_per_m2 = 0.0;             ///< dz(Z) = this * Z^2 (the support test's)
  double forward_tolerance_m = 0.1;             ///< the support test's see_through_tolerance_m
  int fattening_px = 0;                         ///< the side is this far inside the last flank column (detector: fattening_blocks x block)
};

/// Widens the obstacles (sorted by range, nearest first). Returns how many grew.
int grow_flanks(std::vector<Obstacle>& obstacles, const PlaneFrame& frame, const FlankInput& input,
                const FlankOptions& options, const BoxOptions& boxes);

}  // namespace tidewatch::surface
