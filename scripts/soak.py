#!/usr/bin/python3
"""Soak test: long runs of `tidewatch avoid` and `tidewatch detect` with their resident memory sampled.

Each run is started as a child process; every --interval-s its VmRSS (/proc/PID/status) and the frames
done so far (lines of its JSONL) are sampled. After the warm-up (the first --warmup-frac of the frames)
the resident memory may grow by at most --limit-mb over its value at the end of the warm-up; the peak
after the warm-up is what counts. The curve is printed as a table (at most --rows rows, evenly spaced,
the peak row included) and written in full to OUT/<run>_rss.csv.

  avoid   synthetic underwater stream, 640x360, --no-video (the video encoder would dominate the run and
          is not what the soak is after: it checks the pipeline and the per-frame bookkeeping)
  detect  synthetic maritime stereo, --no-video

Exit code 0 when every run finished with exit code 0 and within the limit, 1 otherwise.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


class LineCounter:
    """Counts the lines of a file that is being appended to, reading only what is new."""

    def __init__(self, paths):
        self.paths = paths
        self.offset = 0
        self.lines = 0
        self.path = None

    def count(self):
        # The first of the paths that exists; when it goes away (the partial file renamed to its final
        # name at the end), the next one, read on from the same offset.
        for _ in range(2):
            if self.path is None or not os.path.exists(self.path):
                self.path = next((p for p in self.paths if os.path.exists(p)), None)
            if self.path is None:
                return self.lines
            try:
                with open(self.path, "rb") as f:
                    f.seek(self.offset)
                    chunk = f.read()
            except OSError:
                self.path = None
                continue
            self.offset += len(chunk)
            self.lines += chunk.count(b"\n")
            break
        return self.lines


def run_one(name, cmd, jsonl, frames, args, out_dir):
    print(f"== {name}: {frames} frames: {' '.join(cmd)}", flush=True)
    log_path = os.path.join(out_dir, f"{name}.log")
    stem, ext = os.path.splitext(jsonl)
    counter = LineCounter([stem + ".partial" + ext, jsonl])  # written as NAME.partial.jsonl until finished
    samples = []  # (seconds, frames, rss_kb)
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log)
        while proc.poll() is None:
            rss = rss_kb(proc.pid)
            if rss is not None:
                samples.append((time.monotonic() - t0, counter.count(), rss))
            time.sleep(args.interval_s)
        code = proc.wait()
    wall = time.monotonic() - t0
    done = counter.count()
    with open(os.path.join(out_dir, f"{name}_rss.csv"), "w") as f:
        f.write("time_s,frames,rss_kb\n")
        for t, n, r in samples:
            f.write(f"{t:.1f},{n},{r}\n")
    ok = True
    if code != 0:
        print(f"{name}: exit code {code} (see {log_path})")
        ok = False
    if done < frames:
        print(f"{name}: {done} of {frames} frames written")
        ok = False
    warm = [s for s in samples if s[1] >= args.warmup_frac * frames]
    if len(warm) < 2:
        print(f"{name}: fewer than 2 samples after the warm-up; run longer or sample more often")
        return False
    base = warm[0]
    peak = max(warm, key=lambda s: s[2])
    growth_kb = peak[2] - base[2]
    print_table(name, samples, base, peak, args.rows)
    limit_kb = args.limit_mb * 1024
    verdict = "ok" if growth_kb <= limit_kb else "FAIL"
    print(f"{name}: {done} frames in {wall:.0f} s ({done / max(wall, 1e-9):.1f} frames/s); RSS {samples[0][2]} kB at "
          f"start, {base[2]} kB after the warm-up ({base[1]} frames), peak {peak[2]} kB at frame {peak[1]}, "
          f"end {samples[-1][2]} kB; growth after warm-up {growth_kb} kB (limit {limit_kb:.0f} kB): {verdict}",
          flush=True)
    return ok and growth_kb <= limit_kb


def print_table(name, samples, base, peak, rows):
    step = max(1, len(samples) // rows)
    picked = sorted(set(list(range(0, len(samples), step)) + [len(samples) - 1, samples.index(base), samples.index(peak)]))
    print(f"{name}: time_s  frames  rss_kb  (growth over the end of the warm-up)")
    for i in picked:
        t, n, r = samples[i]
        mark = "  <- end of warm-up" if samples[i] is base else ("  <- peak" if samples[i] is peak else "")
        print(f"{name}: {t:7.1f} {n:7d} {r:7d}  ({r - base[2]:+d}){mark}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cli", default="build/tidewatch", help="the tidewatch executable")
    p.add_argument("--avoid-frames", type=int, default=100000)
    p.add_argument("--detect-frames", type=int, default=20000)
    p.add_argument("--out", default="out/soak", help="where the logs and the RSS curves go")
    p.add_argument("--interval-s", type=float, default=1.0, help="sampling period")
    p.add_argument("--warmup-frac", type=float, default=0.1, help="fraction of the frames that is warm-up")
    p.add_argument("--limit-mb", type=float, default=1.0, help="allowed RSS growth after the warm-up")
    p.add_argument("--rows", type=int, default=30, help="rows of the printed curve")
    args = p.parse_args()
    if not os.access(args.cli, os.X_OK):
        sys.exit(f"soak: {args.cli} is not an executable (build first: make build)")
    os.makedirs(args.out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="tidewatch-soak-")
    ok = True
    try:
        runs = []
        if args.avoid_frames > 0:
            d = os.path.join(work, "avoid")
            runs.append(("avoid", [args.cli, "avoid", "synthetic", "--frames", str(args.avoid_frames), "--no-video",
                                   "-q", "-o", d], os.path.join(d, "frames.jsonl"), args.avoid_frames))
        if args.detect_frames > 0:
            d = os.path.join(work, "detect")
            runs.append(("detect", [args.cli, "detect", "synthetic", "--frames", str(args.detect_frames), "--no-video",
                                    "-q", "-o", d], os.path.join(d, "detections.jsonl"), args.detect_frames))
        for name, cmd, jsonl, frames in runs:
            ok = run_one(name, cmd, jsonl, frames, args, args.out) and ok
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("soak: " + ("passed" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
