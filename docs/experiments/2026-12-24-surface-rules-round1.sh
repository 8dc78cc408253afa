#!/usr/bin/env bash
# Round 1 of the rule ablation: every extension rule of the surface detector as it stood before the
# deletions, switched off one at a time (three off-by-default options switched on), on fresh seeds
# 1001-1096 that no choice was tuned on. One `tidewatch ablate` run per scenario (all variants on the same
# rendered frames and the same StereoBM result). Usage: ROUND1_OUT=out/ablation1 this-script [SCENARIO...]
set -euo pipefail
tw=${TIDEWATCH:-build/tidewatch}
out=${ROUND1_OUT:-out/ablation1}
frames=${FRAMES:-20}
mkdir -p "$out"
variants=(
  "no_near_epsilon:above.near_epsilon_m=0.2"
  "no_thinning:above.thin_face_points=0"
  "no_upright:upright.enabled=false"
  "no_level:level.enabled=false"
  "no_floating:objects.max_base_height_m=0"
  "no_merge:objects.merge_gap_m=0"
  "no_support:objects.max_see_through=1"
  "with_support_slices:objects.support_slice_m=0.3"
  "no_unseen_base:objects.max_seen_below=0"
  "no_unseen_growth:objects.max_unseen_growth_m=0"
  "no_hidden_base:objects.min_hidden_below=0"
  "no_slope:objects.min_rise_angle_deg=0,objects.max_rise_angle_deg=180"
  "no_slope_slices:objects.rise_slice_m=0"
  "no_overlap_3d:boxes.overlap_3d_margin_m=-1"
  "no_footprint_percentile:boxes.footprint_percentile=0"
  "no_extend_to_water:boxes.extend_to_water=false"
  "no_top_from_members:boxes.top_from_members=false"
  "no_bottom_at_level:boxes.bottom_at_water_level=false"
  "no_crest:boxes.crest_min_aspect=0"
  "no_mirror:reflections.enabled=false"
  "no_mix:reflections.mix_test=false"
  "no_image_above:reflections.use_image_above=false"
  "no_mirror_height_floor:reflections.min_mirror_height_fraction=0"
  "no_mirror_residual:reflections.mirror_colour_residual=0.25"
  "no_skirts:skirts.enabled=false"
  "no_enclosed:enclosed.enabled=false"
  "no_occluded_gaps:bridge.occluded_gaps=false"
  "no_occluder_boxes:bridge.occluder_boxes=false"
  "with_unmatched_bridge:bridge.enabled=true"
  "no_colour_growth:colour_growth.enabled=false"
  "no_flanks:flanks.enabled=false"
)
args=()
for v in "${variants[@]}"; do args+=(--variant "$v"); done
declare -A seeds=([open]=1001-1096 [empty]=1001-1048 [reflections]=1001-1048 [pier]=1001-1024 [ship]=1001-1024)
scenarios=("$@")
[ ${#scenarios[@]} -gt 0 ] || scenarios=(open empty reflections pier ship)
for s in "${scenarios[@]}"; do
  nice -n 10 "$tw" ablate --scenario "$s" --seeds "${seeds[$s]}" --frames "$frames" -q "${args[@]}" \
    -o "$out/$s.json" > "$out/$s.md"
done
