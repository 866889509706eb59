#!/usr/bin/python3
"""Paired closed-loop comparison of ego arms (issue #21): per-run metrics, a composite score, paired differences.

Reads RUNS/<run>/<arm>/ego.json (written by `actseq replay --ego-policy ...`; <run> is one scenario + seed + ego,
driven once per arm) and writes, for every arm against the reference arm (default: `default`), the paired difference
of every metric: mean, a percentile bootstrap 95 % interval (10,000 resamples of runs, fixed seed) and two p values,
a paired sign-flip randomisation test (10,000 sign draws, fixed seed; exact for <= 16 runs) and Student's paired t.
Runs missing an arm, or where a metric is undefined in either arm, are left out of that row (n says how many stayed).
The oracle check passes when the oracle arm differs from the reference on the primary metric with sign-flip p < 0.01
and the difference points the metric's better way.

The composite score (per run, in [0, 1], in the style of nuPlan's closed-loop score: a multiplier times a weighted
mean of sub-scores; progress is measured against the reference arm's run, as nuPlan measures it against the expert's):
  no_collision  0 when the ego collided (SUMO's collision check), else 1        (multiplier)
  ttc           min(1, minimum time-to-collision / threshold), 1 if it never closed in     weight 5
  progress      min(1, reference travel time / travel time), 0 if only the reference arrived     weight 5
  braking       1 / (1 + hard-braking events)                                               weight 4
  comfort       1 / (1 + seconds outside the comfort bounds)                                weight 2
  score = no_collision * (5 ttc + 5 progress + 4 braking + 2 comfort) / 16

  scripts/closed_loop_check.py RUNS [--reference default] [--primary hard_braking_events] [--json OUT.json]
"""
import argparse
import json
import math
import random
import sys
from pathlib import Path

from scipy import stats

# (key, label, better): key in ego.json "metrics" or a derived one (score, sub-scores).
METRICS = [
    ("collisions", "collisions", "lower"),
    ("hard_braking_events", "hard-braking events (< -3 m/s^2)", "lower"),
    ("hard_braking_at_cut_ins", "hard braking from 1 s before to 3 s after a cut-in", "lower"),
    ("strongest_deceleration_mps2", "strongest deceleration (m/s^2)", "lower"),
    ("min_ttc_s", "minimum time-to-collision (s)", "higher"),
    ("time_below_ttc_s", "time below the TTC threshold (s)", "lower"),
    ("ttc_conflicts", "TTC conflicts (runs below the threshold)", "lower"),
    ("min_time_gap_s", "minimum time gap (s)", "higher"),
    ("min_time_gap_after_cut_in_s", "minimum time gap in the 3 s after a cut-in (s)", "higher"),
    ("time_below_1s_gap_s", "time below a 1 s time gap (s)", "lower"),
    ("travel_time_s", "travel time (s)", "lower"),
    ("max_accel_mps2", "strongest acceleration over 0.5 s (m/s^2)", "lower"),
    ("max_abs_jerk_mps3", "strongest |jerk| over 0.5 s (m/s^3)", "lower"),
    ("time_uncomfortable_s", "time outside the comfort bounds (s)", "lower"),
    ("cut_ins", "cut-ins in front of the ego", ""),
    ("interventions", "interventions started", ""),
    ("unnecessary_interventions", "interventions without a realised conflict", "lower"),
    ("score", "composite score", "higher"),
    ("score_ttc", "sub-score ttc", "higher"),
    ("score_progress", "sub-score progress", "higher"),
    ("score_braking", "sub-score braking", "higher"),
    ("score_comfort", "sub-score comfort", "higher"),
]
WEIGHTS = {"ttc": 5, "progress": 5, "braking": 4, "comfort": 2}


def read_runs(root):
    """{run: {arm: metrics}} from RUNS/<run>/<arm>/ego.json."""
    runs = {}
    for path in sorted(Path(root).glob("*/*/ego.json")):
        try:
            metrics = json.loads(path.read_text())["metrics"]
        except (json.JSONDecodeError, KeyError) as error:
            sys.exit(f"{path}: not an ego.json ({error})")
        runs.setdefault(path.parent.parent.name, {})[path.parent.name] = metrics
    return runs


def sub_scores(metrics, reference, threshold_s):
    ttc = 1.0 if metrics.get("min_ttc_s") is None else min(1.0, metrics["min_ttc_s"] / threshold_s)
    own, ref = metrics.get("travel_time_s"), reference.get("travel_time_s")
    if own is None:
        progress = 1.0 if ref is None else 0.0
    else:
        progress = 1.0 if ref is None else min(1.0, ref / own)
    braking = 1.0 / (1.0 + metrics["hard_braking_events"])
    comfort = 1.0 / (1.0 + metrics.get("time_uncomfortable_s", 0.0))
    parts = {"ttc": ttc, "progress": progress, "braking": braking, "comfort": comfort}
    no_collision = 0.0 if metrics.get("collisions", 0) > 0 else 1.0
    score = no_collision * sum(WEIGHTS[k] * v for k, v in parts.items()) / sum(WEIGHTS.values())
    return {"score": score, **{f"score_{k}": v for k, v in parts.items()}}


def sign_flip_p(diffs, draws=10000, seed=21):
    """Two-sided p of the mean paired difference under random signs (exact enumeration for <= 16 runs)."""
    n = len(diffs)
    observed = abs(sum(diffs)) - 1e-12
    if n <= 16:
        hits = sum(1 for mask in range(2**n) if abs(sum(d if mask >> i & 1 else -d for i, d in enumerate(diffs))) >= observed)
        return hits / 2**n
    rng = random.Random(seed)
    hits = sum(1 for _ in range(draws) if abs(sum(d if rng.random() < 0.5 else -d for d in diffs)) >= observed)
    return (hits + 1) / (draws + 1)


def bootstrap_interval(diffs, resamples=10000, seed=12):
    rng = random.Random(seed)
    n = len(diffs)
    means = sorted(sum(rng.choice(diffs) for _ in range(n)) / n for _ in range(resamples))
    return means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def paired(runs, arm, reference, key, resamples=10000):
    pairs = [(r[reference][key], r[arm][key]) for r in runs.values()
             if arm in r and reference in r and r[reference].get(key) is not None and r[arm].get(key) is not None]
    if len(pairs) < 2:
        return None
    diffs = [b - a for a, b in pairs]
    n = len(diffs)
    mean = sum(diffs) / n
    sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (n - 1))
    if sd == 0:  # every run moved by the same amount: certain if that amount is not zero
        t_p = 0.0 if mean != 0 else 1.0
    else:
        t_p = 2 * stats.t.sf(abs(mean / (sd / math.sqrt(n))), n - 1)
    low, high = bootstrap_interval(diffs, resamples)
    return {"n": n, "reference_mean": sum(a for a, _ in pairs) / n, "arm_mean": sum(b for _, b in pairs) / n,
            "mean_difference": mean, "bootstrap_95": [low, high], "p_sign_flip": sign_flip_p(diffs, resamples),
            "p_t": t_p}


def improves(key, mean_difference):
    """Whether an arm-minus-reference difference points the way the metric's "better" column says."""
    better = next((b for k, _, b in METRICS if k == key), "")
    return (better == "lower" and mean_difference < 0) or (better == "higher" and mean_difference > 0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", help="folder of <run>/<arm>/ego.json")
    parser.add_argument("--reference", default="default")
    parser.add_argument("--primary", default="hard_braking_events", help="the metric the oracle check is made on")
    parser.add_argument("--ttc-threshold", type=float, default=1.5, help="as EgoMetricsParams::ttc_threshold_s")
    parser.add_argument("--resamples", type=int, default=10000, help="bootstrap resamples (and sign draws)")
    parser.add_argument("--json", help="write the numbers here too")
    args = parser.parse_args()
    runs = read_runs(args.runs)
    if not runs:
        sys.exit(f"{args.runs}: no <run>/<arm>/ego.json")
    for arms in runs.values():
        if args.reference in arms:
            for arm, metrics in arms.items():
                metrics.update(sub_scores(metrics, arms[args.reference], args.ttc_threshold))
    arms = sorted({a for r in runs.values() for a in r} - {args.reference})
    summary = {"reference": args.reference, "primary_metric": args.primary, "runs": len(runs), "arms": {}}
    print(f"{len(runs)} runs; reference arm {args.reference}; primary metric {args.primary}")
    print(f"{'metric':52s} {'arm':>12s} {'n':>4s} {'ref':>8s} {'arm':>8s} {'diff':>8s} {'bootstrap 95 %':>20s} "
          f"{'p flip':>7s} {'p t':>7s}")
    for arm in arms:
        rows = {}
        for key, label, _ in METRICS:
            row = paired(runs, arm, args.reference, key, args.resamples)
            if row is None:
                continue
            rows[key] = row
            low, high = row["bootstrap_95"]
            print(f"{label:52s} {arm:>12s} {row['n']:4d} {row['reference_mean']:8.3f} {row['arm_mean']:8.3f} "
                  f"{row['mean_difference']:+8.3f} [{low:+8.3f}, {high:+8.3f}] {row['p_sign_flip']:7.4f} "
                  f"{row['p_t']:7.4f}")
        summary["arms"][arm] = rows
    if "oracle" in summary["arms"] and args.primary in summary["arms"]["oracle"]:
        check = summary["arms"]["oracle"][args.primary]
        # The oracle must be better than the default, not merely different: a significantly worse oracle fails.
        better = improves(args.primary, check["mean_difference"])
        passes = check["p_sign_flip"] < 0.01 and better
        summary["oracle_check"] = {"metric": args.primary, "p_sign_flip": check["p_sign_flip"],
                                   "oracle_better": better, "passes": passes}
        print(f"oracle check on {args.primary}: p = {check['p_sign_flip']:.4f}, oracle "
              f"{'better' if better else 'not better'} ({'passes' if passes else 'fails'}, n = {check['n']})")
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
