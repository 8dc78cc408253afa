#!/usr/bin/env bash
# Reproduces Table 1 of paper 002 on the synthetic benchmark (docs/tracking.md):
# 20 seeded maritime sequences (open 11-18, empty 21-24, reflections 31-34, pier 41-42, ship 51-52),
# 60 frames each at 640x480, then `tidewatch eval --table1` with the fingerprint bin-width sweep and the
# per-frame FP plot of one sequence.  Usage: scripts/table1.sh [OUT_DIR] [extra `sim maritime` args...]
set -euo pipefail
out=${1:-out/table1}
shift || true
tw=${TIDEWATCH:-build/tidewatch}
frames=${FRAMES:-60}
mkdir -p "$out/sequences"
specs=(open:11 open:12 open:13 open:14 open:15 open:16 open:17 open:18
       empty:21 empty:22 empty:23 empty:24
       reflections:31 reflections:32 reflections:33 reflections:34
       pier:41 pier:42 ship:51 ship:52)
dirs=()
for spec in "${specs[@]}"; do
  scenario=${spec%%:*}
  seed=${spec##*:}
  dir="$out/sequences/seq_${scenario}_${seed}"
  dirs+=("$dir")
  if [ ! -f "$dir/calibration.yaml" ]; then
    "$tw" sim maritime -o "$dir" --frames "$frames" --seed "$seed" --scenario "$scenario" --overwrite -q \
      --set camera.width_px=640 --set camera.height_px=480 "$@"
  fi
done
"$tw" eval --table1 "${dirs[@]}" -o "$out/eval" --overwrite \
  --sweep-bin-width 0.1 0.25 0.5 0.75 1.0 1.5 2.0 --plot seq_reflections_31
