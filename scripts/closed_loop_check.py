#!/usr/bin/python3
"""Paired closed-loop comparison of ego arms (issue #21): per-run metrics, a composite score, paired differences.

Reads RUNS/<run>/<arm>/ego.json (written by `actseq replay --ego-policy ...`; <run> is one scenario + seed + ego,
driven once per arm) and writes, for every arm against the reference arm (default: `default`), the paired difference
of every metric: mean, a percentile bootstrap 95 % interval (10,000 resamples, fixed seed) and two p values, a paired
sign-flip randomisation test (10,000 sign draws, fixed seed; exact for <= 16 clusters) and Student's paired t.

Clusters: the egos of one scenario and seed share their traffic, so they are not independent pairs. A run's cluster
is RUNS/<run>/run.json's "cluster" (scripts/closed_loop_study.py writes "<scenario>-s<seed>"); without run.json each
run is its own cluster. Resampling, sign flips and Student's t (cluster-robust standard error, clusters - 1 degrees of
freedom) are all made over clusters; the mean difference is the mean over runs.

Missing values are filled, not dropped (dropping biases TTC and travel time: the runs that never closed in or never
arrived are exactly the informative ones):
  min_ttc_s                     never closed in on a leader -> the cap (--ttc-cap, 10 s); values above it capped too
  min_time_gap_s, min_time_gap_after_cut_in_s
                                no leader while moving / no cut-in -> the cap (--gap-cap, 3 s); values capped too
  travel_time_s                 did not arrive -> censored at the time it was seen (a lower bound: samples x step)
Each row says how many values were filled per arm. Any other metric left undefined in a run is left out of that row.
ego.json files from before the collision check (no "collisions") or without metric_parameters are refused; the TTC
threshold (of the composite's TTC sub-score) is metric_parameters.ttc_threshold_s, the same in every file.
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
import sys
from pathlib import Path

import numpy as np
from scipy import stats

# (key, label, better): key in ego.json "metrics" or a derived one (score, sub-scores).
METRICS = [
    ("collisions", "collisions", "lower"),
    ("hard_braking_events", "hard-braking events (< -3 m/s^2)", "lower"),
    ("hard_braking_at_cut_ins", "hard braking from 1 s before to 3 s after a cut-in", "lower"),
    ("strongest_deceleration_mps2", "strongest deceleration (m/s^2)", "lower"),
    ("min_ttc_s", "minimum time-to-collision (s, capped)", "higher"),
    ("time_below_ttc_s", "time below the TTC threshold (s)", "lower"),
    ("ttc_conflicts", "TTC conflicts (runs below the threshold)", "lower"),
    ("min_time_gap_s", "minimum time gap (s, capped)", "higher"),
    ("min_time_gap_after_cut_in_s", "minimum time gap in the 3 s after a cut-in (s, capped)", "higher"),
    ("time_below_1s_gap_s", "time below a 1 s time gap (s)", "lower"),
    ("time_below_1s_gap_after_cut_in_s", "time below a 1 s time gap in the 3 s after a cut-in (s)", "lower"),
    ("travel_time_s", "travel time (s, censored at the run's end)", "lower"),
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
KNOWN_METRICS = {k for k, _, _ in METRICS}
WEIGHTS = {"ttc": 5, "progress": 5, "braking": 4, "comfort": 2}
NOT_METRICS = {"samples"}  # counts of the series, not outcomes
# Never undefined in a replay's ego.json (counts and the score's inputs); the others are null when they do not apply.
REQUIRED_METRICS = {"collisions", "hard_braking_events", "cut_ins", "interventions", "unnecessary_interventions"}
DEFAULT_STEP_S = 0.1  # the replay's simulation step, when ego_series.csv does not say


class CheckError(Exception):
    """A run folder that cannot be compared; the message names the file."""


def read_ego(path):
    """The metrics of one ego.json, its TTC threshold and how long the ego was seen (for censoring)."""
    try:
        ego = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise CheckError(f"{path}: not an ego.json ({error})") from error
    metrics = ego.get("metrics") if isinstance(ego, dict) else None
    if not isinstance(metrics, dict):
        raise CheckError(f"{path}: not an ego.json (no \"metrics\" object)")
    # Files from before SUMO's collision check read as collision-free; they cannot be scored.
    if "collisions" not in metrics:
        raise CheckError(f"{path}: no \"collisions\" metric (an ego.json from before the collision check); rerun it")
    threshold = (ego.get("metric_parameters") or {}).get("ttc_threshold_s")
    if not isinstance(threshold, (int, float)) or threshold <= 0:
        raise CheckError(f"{path}: no metric_parameters.ttc_threshold_s (an ego.json from before issue #21); rerun it")
    samples = metrics.get("samples")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise CheckError(f"{path}: metrics.samples must be a count, not {samples!r}")
    if not samples:
        raise CheckError(f"{path}: the ego was never seen (samples 0): wrong ego id for this scenario and duration?")
    values = {}
    for key, value in metrics.items():
        if key in NOT_METRICS:
            continue
        # A value of another type is a damaged or hand-edited file: dropping it would silently drop, e.g., the
        # primary metric and with it the oracle check.
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not math.isfinite(value)):
            raise CheckError(f"{path}: metrics.{key} must be a finite number or null, not {value!r}")
        if key in REQUIRED_METRICS and value is None:
            raise CheckError(f"{path}: metrics.{key} is null; every run has a value for it")
        if value is not None and value < 0 and key in KNOWN_METRICS:  # counts, durations, magnitudes, times
            raise CheckError(f"{path}: metrics.{key} is negative ({value})")
        values[key] = value
    return values, float(threshold), samples * series_step_s(path.parent / "ego_series.csv")


def series_step_s(series_path):
    """The step between the first two rows of ego_series.csv (T_S,...), or the replay's 0.1 s."""
    try:
        with series_path.open() as f:
            f.readline()
            first, second = f.readline(), f.readline()
        step = float(second.split(",")[0]) - float(first.split(",")[0])
        return step if step > 0 else DEFAULT_STEP_S
    except (OSError, ValueError, IndexError):
        return DEFAULT_STEP_S


def read_runs(root):
    """(runs, ttc threshold): runs = {run: {"cluster": str, "arms": {arm: {"values", "seen_s"}}}}."""
    runs, threshold, threshold_file = {}, None, None
    for path in sorted(Path(root).glob("*/*/ego.json")):
        values, file_threshold, seen_s = read_ego(path)
        if threshold is None:
            threshold, threshold_file = file_threshold, path
        elif file_threshold != threshold:
            raise CheckError(f"{path}: TTC threshold {file_threshold} s, but {threshold} s in {threshold_file}; "
                             "a study compares runs scored alike")
        run_dir = path.parent.parent
        if run_dir.name not in runs:
            runs[run_dir.name] = {"cluster": read_cluster(run_dir), "arms": {}}
        runs[run_dir.name]["arms"][path.parent.name] = {"values": values, "seen_s": seen_s}
    return runs, threshold


def read_cluster(run_dir):
    info_path = run_dir / "run.json"
    if not info_path.exists():
        return run_dir.name
    try:
        return str(json.loads(info_path.read_text())["cluster"])
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise CheckError(f"{info_path}: no \"cluster\" ({error})") from error


def fill_missing(values, seen_s, ttc_cap_s, gap_cap_s):
    """The values with TTC and gaps capped and travel time censored; {metric: filled?} beside them."""
    out, filled = dict(values), {}
    for key, cap in (("min_ttc_s", ttc_cap_s), ("min_time_gap_s", gap_cap_s), ("min_time_gap_after_cut_in_s", gap_cap_s)):
        if key in out:
            filled[key] = out[key] is None
            out[key] = cap if out[key] is None else min(out[key], cap)
    if "travel_time_s" in out:
        filled["travel_time_s"] = out["travel_time_s"] is None
        if out["travel_time_s"] is None:
            out["travel_time_s"] = seen_s
    return out, filled


def sub_scores(metrics, reference, threshold_s):
    """The composite score and its parts from one run's raw values (None = never closed in / did not arrive)."""
    ttc = 1.0 if metrics.get("min_ttc_s") is None else min(1.0, metrics["min_ttc_s"] / threshold_s)
    own, ref = metrics.get("travel_time_s"), reference.get("travel_time_s")
    if own is None:
        progress = 1.0 if ref is None else 0.0
    else:
        progress = 1.0 if ref is None else min(1.0, ref / own)
    braking = 1.0 / (1.0 + metrics["hard_braking_events"])
    comfort = 1.0 / (1.0 + (metrics.get("time_uncomfortable_s") or 0.0))
    parts = {"ttc": ttc, "progress": progress, "braking": braking, "comfort": comfort}
    no_collision = 0.0 if metrics.get("collisions", 0) > 0 else 1.0
    score = no_collision * sum(WEIGHTS[k] * v for k, v in parts.items()) / sum(WEIGHTS.values())
    return {"score": score, **{f"score_{k}": v for k, v in parts.items()}}


def prepare(runs, reference, threshold_s, ttc_cap_s=10.0, gap_cap_s=3.0):
    """Per run and arm the comparable values (filled, plus the composite) and which were filled."""
    for run in runs.values():
        ref_raw = run["arms"].get(reference, {}).get("values")
        for arm in run["arms"].values():
            raw = arm["values"]
            arm["filled_values"], arm["filled"] = fill_missing(raw, arm["seen_s"], ttc_cap_s, gap_cap_s)
            if ref_raw is not None and "hard_braking_events" in raw:
                arm["filled_values"].update(sub_scores(raw, ref_raw, threshold_s))
    return runs


class ClusterStats:
    """Cluster bootstrap, sign flips and Student's t over clusters, vectorised; the same draws for every metric of a
    given cluster count (fixed seeds), so results depend only on the data."""

    def __init__(self, resamples=10000):
        self.resamples = resamples
        self._indices, self._signs = {}, {}

    def indices(self, clusters):
        if clusters not in self._indices:
            rng = np.random.default_rng([12, clusters])
            self._indices[clusters] = rng.integers(0, clusters, size=(self.resamples, clusters))
        return self._indices[clusters]

    def signs(self, clusters):
        if clusters not in self._signs:
            if clusters <= 16:  # every sign pattern: exact
                bits = (np.arange(2**clusters)[:, None] >> np.arange(clusters)) & 1
            else:
                bits = np.random.default_rng([21, clusters]).integers(0, 2, size=(self.resamples, clusters))
            self._signs[clusters] = 1.0 - 2.0 * bits
        return self._signs[clusters]

    def bootstrap_95(self, sums, counts):
        idx = self.indices(len(sums))
        means = np.sort(sums[idx].sum(axis=1) / counts[idx].sum(axis=1))
        return [float(means[int(0.025 * self.resamples)]), float(means[int(0.975 * self.resamples) - 1])]

    def sign_flip_p(self, sums):
        """Two-sided p of the mean difference under random signs per cluster."""
        observed = abs(sums.sum())
        signs = self.signs(len(sums))
        hits = int(np.count_nonzero(np.abs(signs @ sums) >= observed - 1e-9 * max(1.0, observed)))
        if len(sums) <= 16:
            return hits / len(signs)
        return (hits + 1) / (len(signs) + 1)

    @staticmethod
    def t_p(sums, counts):
        """Student's t on the run mean with the cluster-robust standard error (= the paired t with one run per
        cluster)."""
        clusters, n = len(sums), counts.sum()
        mean = sums.sum() / n
        spread = float(((sums - counts * mean) ** 2).sum())
        if spread <= 1e-24 * max(1.0, mean * mean):  # every cluster moved by the same amount
            return 0.0 if mean != 0 else 1.0
        se = math.sqrt(clusters / (clusters - 1) * spread) / n
        return float(2 * stats.t.sf(abs(mean / se), clusters - 1))


def grouped(clusters, values):
    """Per-cluster sums and counts of `values` (runs in any order)."""
    names, inverse = np.unique(np.array(clusters), return_inverse=True)
    sums = np.bincount(inverse, weights=np.asarray(values, dtype=float), minlength=len(names))
    counts = np.bincount(inverse, minlength=len(names)).astype(float)
    return sums, counts


def metric_keys(runs):
    """The known metrics in table order, then any other numeric one the files carry (a new metric of a newer replay)."""
    present = {k for r in runs.values() for a in r["arms"].values() for k in a.get("filled_values", {})}
    known = [k for k, _, _ in METRICS if k in present]
    return known + sorted(present - set(known))


def paired(runs, arm, reference, key, cluster_stats):
    """Arm minus reference on one metric over the runs that have both, or None below two clusters."""
    ref_values, arm_values, clusters, filled_ref, filled_arm = [], [], [], 0, 0
    for run in runs.values():
        a, r = run["arms"].get(arm), run["arms"].get(reference)
        if a is None or r is None:
            continue
        va, vr = a["filled_values"].get(key), r["filled_values"].get(key)
        if va is None or vr is None:
            continue
        ref_values.append(vr)
        arm_values.append(va)
        clusters.append(run["cluster"])
        filled_ref += r["filled"].get(key, False)
        filled_arm += a["filled"].get(key, False)
    if len(set(clusters)) < 2:
        return None
    diffs = np.asarray(arm_values, dtype=float) - np.asarray(ref_values, dtype=float)
    sums, counts = grouped(clusters, diffs)
    n = len(diffs)
    return {"n": n, "clusters": len(sums), "reference_mean": float(np.mean(ref_values)),
            "arm_mean": float(np.mean(arm_values)), "mean_difference": float(diffs.sum() / n),
            "bootstrap_95": cluster_stats.bootstrap_95(sums, counts), "p_sign_flip": cluster_stats.sign_flip_p(sums),
            "p_t": ClusterStats.t_p(sums, counts), "filled": {"reference": filled_ref, "arm": filled_arm}}


def arm_mean(runs, arm, key, cluster_stats):
    """The arm's mean of one metric with its cluster-bootstrap 95 % interval, or None without a value."""
    values, clusters, filled = [], [], 0
    for run in runs.values():
        a = run["arms"].get(arm)
        if a is None or a["filled_values"].get(key) is None:
            continue
        values.append(a["filled_values"][key])
        clusters.append(run["cluster"])
        filled += a["filled"].get(key, False)
    if not values:
        return None
    sums, counts = grouped(clusters, values)
    interval = cluster_stats.bootstrap_95(sums, counts) if len(sums) >= 2 else None
    return {"n": len(values), "mean": float(np.mean(values)), "ci95": interval, "filled": filled}


def better_way(key, overrides=None):
    if overrides and key in overrides:
        return overrides[key]
    return next((b for k, _, b in METRICS if k == key), "")


def improves(key, mean_difference, overrides=None):
    """Whether an arm-minus-reference difference points the way the metric's "better" column says."""
    better = better_way(key, overrides)
    return (better == "lower" and mean_difference < 0) or (better == "higher" and mean_difference > 0)


def compare(runs, threshold_s, reference="default", primary="hard_braking_events", oracle="oracle",
            resamples=10000, ttc_cap_s=10.0, gap_cap_s=3.0, better=None):
    """The whole comparison as one JSON-ready dict (deterministic: a function of the files alone)."""
    prepare(runs, reference, threshold_s, ttc_cap_s, gap_cap_s)
    cluster_stats = ClusterStats(resamples)
    arms = sorted({a for r in runs.values() for a in r["arms"]})
    keys = metric_keys(runs)
    summary = {"reference": reference, "primary_metric": primary,
               "primary_better": better_way(primary, better), "runs": len(runs),
               "clusters": len({r["cluster"] for r in runs.values()}), "ttc_threshold_s": threshold_s,
               "ttc_cap_s": ttc_cap_s, "gap_cap_s": gap_cap_s, "resamples": resamples, "means": {}, "arms": {}}
    for arm in arms:
        summary["means"][arm] = {k: m for k in keys if (m := arm_mean(runs, arm, k, cluster_stats)) is not None}
        if arm == reference:
            continue
        summary["arms"][arm] = {k: row for k in keys
                                if (row := paired(runs, arm, reference, k, cluster_stats)) is not None}
    check = oracle_check(summary["arms"], oracle, primary, better)
    if check is not None:
        summary["oracle_check"] = check
    return summary


def oracle_check(arm_rows, oracle, primary, better=None):
    """The oracle-vs-reference check on the primary metric from compare()'s "arms" rows; None without the row."""
    row = arm_rows.get(oracle, {}).get(primary)
    if row is None:
        return None
    # The oracle must be better than the default, not merely different: a significantly worse oracle fails.
    oracle_better = improves(primary, row["mean_difference"], better)
    return {"arm": oracle, "metric": primary, "n": row["n"], "clusters": row["clusters"],
            "mean_difference": row["mean_difference"], "p_sign_flip": row["p_sign_flip"],
            "oracle_better": oracle_better, "passes": row["p_sign_flip"] < 0.01 and oracle_better}


def label_of(key):
    return next((label for k, label, _ in METRICS if k == key), key)


def print_table(summary, out=sys.stdout):
    print(f"{summary['runs']} runs in {summary['clusters']} clusters; reference arm {summary['reference']}; primary "
          f"metric {summary['primary_metric']}", file=out)
    print(f"{'metric':56s} {'arm':>14s} {'n':>4s} {'ref':>8s} {'arm':>8s} {'diff':>8s} {'bootstrap 95 %':>20s} "
          f"{'p flip':>7s} {'p t':>7s}", file=out)
    for arm, rows in summary["arms"].items():
        for key, row in rows.items():
            low, high = row["bootstrap_95"]
            print(f"{label_of(key):56s} {arm:>14s} {row['n']:4d} {row['reference_mean']:8.3f} {row['arm_mean']:8.3f} "
                  f"{row['mean_difference']:+8.3f} [{low:+8.3f}, {high:+8.3f}] {row['p_sign_flip']:7.4f} "
                  f"{row['p_t']:7.4f}", file=out)
    check = summary.get("oracle_check")
    if check:
        print(f"oracle check on {check['metric']}: p = {check['p_sign_flip']:.4f}, oracle "
              f"{'better' if check['oracle_better'] else 'not better'} "
              f"({'passes' if check['passes'] else 'fails'}, n = {check['n']}, {check['clusters']} clusters)", file=out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", help="folder of <run>/<arm>/ego.json")
    parser.add_argument("--reference", default="default")
    parser.add_argument("--primary", default="hard_braking_events", help="the metric the oracle check is made on")
    parser.add_argument("--oracle", default="oracle", help="the arm the oracle check is made on")
    parser.add_argument("--ttc-cap", type=float, default=10.0, help="minimum TTC cap (s; never closing in = cap)")
    parser.add_argument("--gap-cap", type=float, default=3.0, help="time gap cap (s; no leader / no cut-in = cap)")
    parser.add_argument("--resamples", type=int, default=10000, help="bootstrap resamples (and sign draws)")
    parser.add_argument("--json", help="write the numbers here too")
    args = parser.parse_args()
    try:
        runs, threshold = read_runs(args.runs)
    except CheckError as error:
        sys.exit(str(error))
    if not runs:
        sys.exit(f"{args.runs}: no <run>/<arm>/ego.json")
    summary = compare(runs, threshold, args.reference, args.primary, args.oracle, args.resamples, args.ttc_cap,
                      args.gap_cap)
    print_table(summary)
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
