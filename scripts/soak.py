#!/usr/bin/python3
"""Soak test: long runs of `tidewatch avoid` and `tidewatch detect` with their resident memory sampled.

Each run is started as a child process; every --interval-s its VmRSS (/proc/PID/status) and the frames
done so far (lines of its JSONL) are sampled. The first --warmup-frac of the frames is warm-up; the next
--warmup-frac is the reference window, whose highest RSS is the baseline (the highest, not one sample:
each frame allocates and frees a few MB of images, so single samples jump up and down by that much).
The highest RSS anywhere after the warm-up may exceed the baseline by at most --limit-mb. The curve is
printed as a table of --rows spans of the run (lowest and highest RSS in each) and written in full, as it
is sampled, to OUT/<run>_rss.csv.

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
    # The curve is written as it is sampled, so a run cut short still leaves it.
    with open(log_path, "w") as log, open(os.path.join(out_dir, f"{name}_rss.csv"), "w") as csv:
        csv.write("time_s,frames,rss_kb\n")
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log)
        while proc.poll() is None:
            rss = rss_kb(proc.pid)
            if rss is not None:
                samples.append((time.monotonic() - t0, counter.count(), rss))
                csv.write("%.1f,%d,%d\n" % samples[-1])
                csv.flush()
            time.sleep(args.interval_s)
        code = proc.wait()
    wall = time.monotonic() - t0
    done = counter.count()
    ok = True
    if code != 0:
        print(f"{name}: exit code {code} (see {log_path})")
        ok = False
    if done < frames:
        print(f"{name}: {done} of {frames} frames written")
        ok = False
    verdict = judge(name, samples, frames, args)
    print(f"{name}: {done} frames in {wall:.0f} s ({done / max(wall, 1e-9):.1f} frames/s); " + verdict["text"], flush=True)
    return ok and verdict["ok"]


def judge(name, samples, frames, args):
    """Prints the curve and returns {"ok", "text", "baseline_kb", "peak_kb", "growth_kb"}."""
    warm_end = args.warmup_frac * frames
    after = [s for s in samples if s[1] >= warm_end]
    ref = [s for s in after if s[1] < 2 * warm_end]
    if len(ref) < 2:
        print(f"{name}: fewer than 2 samples in the reference window; run longer or sample more often")
        return {"ok": False, "text": "not judged"}
    base = max(ref, key=lambda s: s[2])
    peak = max(after, key=lambda s: s[2])
    growth_kb = peak[2] - base[2]
    print_table(name, samples, base[2], args.rows)
    limit_kb = args.limit_mb * 1024
    ok = growth_kb <= limit_kb
    text = (f"RSS {samples[-1][2]} kB at the end; baseline (highest in frames {int(warm_end)}..{int(2 * warm_end)}) "
            f"{base[2]} kB, highest after the warm-up {peak[2]} kB at frame {peak[1]}: growth {growth_kb} kB "
            f"(limit {limit_kb:.0f} kB): {'ok' if ok else 'FAIL'}")
    return {"ok": ok, "text": text, "baseline_kb": base[2], "peak_kb": peak[2], "growth_kb": growth_kb}


def print_table(name, samples, base_kb, rows):
    """One row per span of the run: its end (time, frames), the lowest and highest RSS sampled in it."""
    print(f"{name}: {'time_s':>8} {'frames':>8} {'rss_min_kb':>10} {'rss_max_kb':>10}  (max - baseline)")
    step = max(1, -(-len(samples) // rows))
    for i in range(0, len(samples), step):
        span = samples[i:i + step]
        lo, hi = min(s[2] for s in span), max(s[2] for s in span)
        print(f"{name}: {span[-1][0]:8.1f} {span[-1][1]:8d} {lo:10d} {hi:10d}  ({hi - base_kb:+d})")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cli", default="build/tidewatch", help="the tidewatch executable")
    p.add_argument("--avoid-frames", type=int, default=100000)
    p.add_argument("--detect-frames", type=int, default=20000)
    p.add_argument("--out", default="out/soak", help="where the logs and the RSS curves go")
    p.add_argument("--interval-s", type=float, default=1.0, help="sampling period")
    p.add_argument("--warmup-frac", type=float, default=0.1, help="fraction of the frames that is warm-up (and the length of the reference window after it)")
    p.add_argument("--limit-mb", type=float, default=1.0, help="allowed growth of the highest RSS after the warm-up over the baseline")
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
