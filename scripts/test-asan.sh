#!/usr/bin/env bash
# Runs every test binary of a sanitizer build tree (default build-asan/) from the project root, as ctest
# does, in SHARDS processes per binary (GoogleTest sharding; a process per test case would start the
# instrumented binaries over a thousand times), JOBS processes at a time, longest binaries first.
# Left out (ASAN_SKIP) are the statistical sweeps, which repeat the code paths of shorter tests of the same
# stage over many seeds and frames (20-250 s each under the sanitizers), and the end-to-end track runs
# (TrackEndToEnd: renderer, detector and tracker, each covered by its own tests here); `make test` runs
# them all. A sanitizer report fails the binary (halt_on_error / abort), and so does a failing test.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${ASAN_BUILD_DIR:-build-asan}
jobs=${JOBS:-$(nproc)}
shards=${SHARDS:-2}
skip=${ASAN_SKIP:-Synthetic.EscapeCircleLiesInTrueFreeSpace:Synthetic.ParticlesDoNotBreakTheDefaultGlobalLight:Steps/AnalysisStep.AgreesWithFullResolutionAndStaysSafe/*:GlobalLight/SyntheticSpearman.*:DetectorStereo.OpenSeaFScore:TrackEndToEnd.*}
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
rm -rf "$build/asan-logs" && mkdir -p "$build/asan-logs"
# Longest first, so that the two slowest binaries do not end up last on one core.
order="test_underwater test_cli test_surface test_tracking test_sim test_courses test_baseline test_link test_eval
       test_readers test_io test_image test_core"
binaries=""
for name in $order; do [ -x "$build/$name" ] && binaries="$binaries $name"; done
for path in "$build"/test_*; do
  name=$(basename "$path")
  [ -x "$path" ] && [ -f "$path" ] && case " $binaries " in *" $name "*) ;; *) binaries="$binaries $name" ;; esac
done
run_one() {
  local name=$1 shard=$2 start=$SECONDS log="$build/asan-logs/$1.$2.log"
  if GTEST_TOTAL_SHARDS=$shards GTEST_SHARD_INDEX=$shard "$build/$name" --gtest_filter="-$skip" --gtest_brief=1 \
      > "$log" 2>&1; then
    echo "ok     $name shard $shard ($((SECONDS - start)) s)"
  else
    echo "FAILED $name shard $shard ($((SECONDS - start)) s): $log"
    return 1
  fi
}
export -f run_one
export build skip shards
status=0
for name in $binaries; do
  for ((shard = 0; shard < shards; ++shard)); do echo "$name $shard"; done
done | xargs -P "$jobs" -L 1 bash -c 'run_one "$0" "$1"' || status=1
if [ "$status" -ne 0 ]; then
  for log in "$build"/asan-logs/*.log; do
    grep -qE '^\[  FAILED  \]|ERROR: (Address|Leak)Sanitizer|runtime error' "$log" || continue
    echo "---- $log"
    grep -E '^\[  FAILED  \]|ERROR: |SUMMARY|runtime error|Failure' "$log" | head -30
  done
fi
exit $status
