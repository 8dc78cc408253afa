#!/usr/bin/env bash
# `make demo`: both pipelines on their built-in synthetic defaults, then one page that shows them.
#   out/demo/avoid      the underwater stream through `tidewatch avoid` (paper 000)
#   out/demo/maritime   a short synthetic maritime stereo sequence (`tidewatch sim maritime`)
#   out/demo/detect     that sequence through `tidewatch detect` (paper 002)
#   out/demo/track      and through `tidewatch track`
#   out/demo/index.html the annotated videos, each run's summary and key figures (open it in a browser)
set -euo pipefail
tw=${1:-build/tidewatch}
out=${2:-out/demo}
mkdir -p "$out"
"$tw" avoid synthetic --frames 300 -q -o "$out/avoid" --overwrite
"$tw" sim maritime -o "$out/maritime" --frames 30 --seed 1 --quiet --overwrite
"$tw" detect "$out/maritime" -o "$out/detect" --overwrite
"$tw" track "$out/maritime" -o "$out/track" --overwrite
"$tw" report "$out/avoid" "$out/detect" "$out/track" -o "$out/index.html" --overwrite \
  --title "tidewatch demo: both pipelines on their synthetic defaults"
echo "demo: open $out/index.html in a browser"
