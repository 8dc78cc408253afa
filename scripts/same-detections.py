#!/usr/bin/python3
"""Checks that two detections.jsonl files (from `tidewatch detect`) hold the same detections: every field
of every frame equal, except the stage times and the keys named with --ignore (dotted paths, e.g.
rejected.see_through_slices). Prints the first differences; exits 1 when there are any.
Usage: scripts/same-detections.py A.jsonl B.jsonl [--ignore key.path]..."""
import json
import sys


def strip(obj, ignored, path=""):
    if isinstance(obj, dict):
        return {k: strip(v, ignored, f"{path}.{k}" if path else k) for k, v in obj.items()
                if (f"{path}.{k}" if path else k) not in ignored and k != "times_ms"}
    if isinstance(obj, list):
        return [strip(v, ignored, path) for v in obj]
    return obj


def diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append(f"{path}: {json.dumps(a)[:80]} != {json.dumps(b)[:80]}")


def main(argv):
    files = [a for a in argv if not a.startswith("--")]
    ignored = {argv[i + 1] for i, a in enumerate(argv) if a == "--ignore"}
    files = [f for f in files if f not in ignored]
    a = [strip(json.loads(l), ignored) for l in open(files[0])]
    b = [strip(json.loads(l), ignored) for l in open(files[1])]
    out = []
    if len(a) != len(b):
        out.append(f"{len(a)} frames against {len(b)}")
    for i, (x, y) in enumerate(zip(a, b)):
        diff(x, y, f"frame {i}", out)
    for line in out[:20]:
        print(line)
    print(f"{len(a)} frames, {len(out)} differences")
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
