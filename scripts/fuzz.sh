#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in build-fuzz/ (clang-14, ASan + UBSan) and runs each for
# FUZZ_SECONDS (default 60) from its seed corpus fuzz/corpus/<name>/, FUZZ_PARALLEL (default 1) at a time.
# New inputs found go to build-fuzz/corpus/<name>/ (the committed seeds are not changed); a crash, leak,
# timeout or oversized allocation is saved as build-fuzz/artifacts/<name>-* and fails the run.
# Prints per target: executions, executions/s, coverage (cov: edges, ft: features) and the verdict.
#   FUZZ_TARGETS="point_cloud imu" limits the run to those targets.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
parallel=${FUZZ_PARALLEL:-1}
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${JOBS:-$(nproc)}
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DTIDEWATCH_FUZZ=ON -DTIDEWATCH_BUILD_TESTS=OFF \
    -DTIDEWATCH_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE= -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
fi
cmake --build "$build" -j "$jobs" --target fuzz_targets

targets=${FUZZ_TARGETS:-$(cd fuzz && ls fuzz_*.cpp | sed -e 's/^fuzz_//' -e 's/\.cpp$//')}
mkdir -p "$build/artifacts" "$build/logs"
run_one() {
  local name=$1
  mkdir -p "$build/corpus/$name"
  # -malloc_limit_mb: no reader may allocate 256 MB at once for an input of a few kB (a header that lies).
  if nice -n 10 "$build/fuzz_$name" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=256 \
      -print_final_stats=1 -artifact_prefix="$build/artifacts/$name-" "$build/corpus/$name" "fuzz/corpus/$name" \
      > "$build/logs/$name.log" 2>&1; then
    echo ok > "$build/logs/$name.verdict"
  else
    echo FAILED > "$build/logs/$name.verdict"
  fi
}
running=0
for t in $targets; do
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$parallel" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

status=0
printf '%-18s %12s %9s %7s %7s  %s\n' target executions exec/s cov ft verdict
for t in $targets; do
  log="$build/logs/$t.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  verdict=$(cat "$build/logs/$t.verdict")
  printf '%-18s %12s %9s %7s %7s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$verdict"
  if [ "$verdict" != ok ]; then
    status=1
    echo "---- $t: $log" >&2
    grep -E '^==[0-9]+==|ERROR|SUMMARY|artifact' "$log" | head -20 >&2 || true
  fi
done
exit $status
