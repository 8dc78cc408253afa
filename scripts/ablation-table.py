#!/usr/bin/python3
"""Summarises `tidewatch ablate -o` files (one per scenario) into the rule table: per variant the pooled
TP/FP/FN and F over all scenarios, F per scenario, the change against the base, and how often a paired
bootstrap over seeds (seeds resampled within each scenario, 2000 draws, fixed seed) finds the base
better. Usage: scripts/ablation-table.py OUT/open.json OUT/empty.json ..."""
import json
import random
import sys


def f_score(tp, fp, fn):
    return 2.0 * tp / max(1, 2 * tp + fp + fn)


def main(paths):
    runs = [json.load(open(p)) for p in paths]
    names = [v["name"] for v in runs[0]["variants"]]
    per = {}  # variant -> scenario -> list of (tp, fp, fn) per seed
    for run in runs:
        for v in run["variants"]:
            per.setdefault(v["name"], {})[run["scenario"]] = [(s["tp"], s["fp"], s["fn"]) for s in v["per_seed"]]
    scenarios = [run["scenario"] for run in runs]

    def pooled(name, picks=None):
        tp = fp = fn = 0
        for sc in scenarios:
            seeds = per[name][sc]
            idx = picks[sc] if picks else range(len(seeds))
            for i in idx:
                tp += seeds[i][0]; fp += seeds[i][1]; fn += seeds[i][2]
        return tp, fp, fn

    rng = random.Random(1)
    draws = []
    for _ in range(2000):
        draws.append({sc: [rng.randrange(len(per["base"][sc])) for _ in per["base"][sc]] for sc in scenarios})
    base_draws = [f_score(*pooled("base", d)) for d in draws]
    base = f_score(*pooled("base"))
    ms = {v["name"]: v["median_post_stereo_ms"] for v in runs[0]["variants"]}
    head = "| variant | TP | FP | FN | F all | dF | P(base better) | " + " | ".join(f"F {s}" for s in scenarios) + \
           f" | ms ({scenarios[0]}) |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for name in names:
        tp, fp, fn = pooled(name)
        f = f_score(tp, fp, fn)
        better = sum(1 for d, b in zip(draws, base_draws) if b > f_score(*pooled(name, d))) / len(draws)
        cols = []
        for sc in scenarios:
            t = [sum(x[k] for x in per[name][sc]) for k in range(3)]
            cols.append(f"{f_score(*t):.4f}" if t[0] + t[2] > 0 else f"FP {t[1]}")
        print(f"| {name} | {tp} | {fp} | {fn} | {f:.4f} | {f - base:+.4f} | {better:.2f} | " + " | ".join(cols) +
              f" | {ms[name]:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
