#!/usr/bin/python3
"""README.md, runs.csv and a figure of the ego study (scripts/study_ego.sh, issue #12 "closing the loop").

Reads WORK/runs/<run>/<policy>/ego.json and the run records WORK/runs/<run>/<policy>.run (key=value lines); writes
OUT/README.md (per-policy means with 95 % confidence intervals, paired differences against the default ego, the
run records), OUT/runs.csv (one row per run and policy) and OUT/paired_differences.png.
Confidence intervals: Student t over runs (paired: the same scenario, seed and ego under each policy), with a
percentile bootstrap (10,000 resamples of runs, fixed seed) beside it for the differences.
"""
import argparse
import csv
import json
import math
import random
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy import stats  # noqa: E402

POLICIES = ["default", "prediction", "oracle"]
# (key in ego.json "metrics", label, unit, better when: "lower" / "higher")
METRICS = [
    ("hard_braking_events", "hard-braking events (< -3 m/s^2)", "", "lower"),
    ("hard_braking_at_cut_ins", "of which from 1 s before to 3 s after a cut-in", "", "lower"),
    ("strongest_deceleration_mps2", "strongest deceleration", "m/s^2", "lower"),
    ("min_time_gap_s", "minimum time gap to the leader", "s", "higher"),
    ("min_time_gap_after_cut_in_s", "minimum time gap in the 3 s after a cut-in", "s", "higher"),
    ("time_below_1s_gap_s", "time below a 1 s time gap", "s", "lower"),
    ("travel_time_s", "travel time", "s", "lower"),
    ("cut_ins", "cut-ins in front of the ego", "", ""),
    ("interventions", "gap openings started", "", ""),
]


def read_record(path):
    if not path.exists():
        return {}
    return dict(line.rstrip("\n").split("=", 1) for line in path.read_text().splitlines() if "=" in line)


def mean_ci(values):
    """Mean and the half width of its 95 % Student t interval (None for fewer than 2 values)."""
    n = len(values)
    if n == 0:
        return None, None
    mean = sum(values) / n
    if n < 2:
        return mean, None
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return mean, stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n)


def bootstrap_ci(values, resamples=10000, seed=12):
    if len(values) < 2:
        return None
    rng = random.Random(seed)
    n = len(values)
    means = sorted(sum(rng.choice(values) for _ in range(n)) / n for _ in range(resamples))
    return means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def fmt(value, digits=2):
    return "-" if value is None else f"{value:.{digits}f}"


def fmt_ci(mean, half, digits=2):
    if mean is None:
        return "-"
    return f"{mean:.{digits}f}" if half is None else f"{mean:.{digits}f} ± {half:.{digits}f}"


def markdown_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join([":---"] + ["---:"] * (len(header) - 1)) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--work", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--command", required=True)
    parser.add_argument("--commit", required=True)
    parser.add_argument("--settings", required=True, help="one line: scenario, duration, egos, parameters")
    parser.add_argument("--notes", help="hand-written reading of the numbers (Markdown), included when it exists")
    args = parser.parse_args()
    work, out = Path(args.work), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    runs = {}  # run name -> policy -> (ego.json, record)
    for run_dir in sorted((work / "runs").iterdir()):
        if not run_dir.is_dir():
            continue
        by_policy = {}
        for policy_dir in sorted(p for p in run_dir.iterdir() if (p / "ego.json").exists()):
            by_policy[policy_dir.name] = (json.loads((policy_dir / "ego.json").read_text()),
                                          read_record(run_dir / f"{policy_dir.name}.run"))
        if all(p in by_policy for p in POLICIES):
            runs[run_dir.name] = by_policy
    names = sorted(runs, key=lambda n: (n.rsplit("-", 1)[0], int(n.rsplit("-", 1)[1])))
    if not names:
        raise SystemExit("no complete run (all three policies) under " + str(work / "runs"))
    # Extra arms (prediction-<threshold>, EXTRA_THRESHOLDS of study_ego.sh) count where every run has them.
    extras = sorted(set.intersection(*(set(runs[n]) for n in names)) - set(POLICIES))
    arms = POLICIES + extras

    def value(name, policy, key):
        return runs[name][policy][0]["metrics"].get(key)

    # runs.csv
    with open(out / "runs.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "policy", "ego", "arrived_s", "false_alarms"] + [m[0] for m in METRICS] + ["wall_s"])
        for name in names:
            for policy in arms:
                report, record = runs[name][policy]
                false_alarms = sum(1 for i in report["interventions"] if not i["cause_changed_lanes"])
                writer.writerow([name, policy, report["ego_id"], report["arrived_s"], false_alarms]
                                + [report["metrics"].get(m[0]) for m in METRICS] + [record.get("seconds", "")])

    # Per-policy means; paired differences against the default over runs where both have the value.
    policy_rows, diff_rows, readings = [], [], []
    figure_data = {}  # (metric, policy) -> (mean difference, half width)
    for key, label, unit, better in METRICS:
        row = [label + (f" ({unit})" if unit else "")]
        for policy in arms:
            values = [value(n, policy, key) for n in names if value(n, policy, key) is not None]
            mean, half = mean_ci(values)
            row.append(fmt_ci(mean, half) + ("" if len(values) == len(names) else f" (n={len(values)})"))
        policy_rows.append(row)
        for policy in arms[1:]:
            pairs = [(value(n, policy, key), value(n, "default", key)) for n in names
                     if value(n, policy, key) is not None and value(n, "default", key) is not None]
            diffs = [a - b for a, b in pairs]
            mean, half = mean_ci(diffs)
            boot = bootstrap_ci(diffs)
            p = None
            if len(diffs) >= 2 and any(d != diffs[0] for d in diffs):
                p = stats.ttest_1samp(diffs, 0.0).pvalue
            verdict = "-"
            if mean is not None and half is not None:
                if mean - half > 0 or mean + half < 0:
                    good = (mean < 0) == (better == "lower") if better else None
                    verdict = "better" if good else ("worse" if good is not None else "differs")
                else:
                    verdict = "no significant difference"
            if verdict != "-":
                readings.append(f"- {policy} vs default, {label}: {verdict} ({fmt_ci(mean, half, 3)}"
                                f"{' ' + unit if unit else ''}, {len(diffs)} paired runs).")
            diff_rows.append([label, policy, len(diffs), fmt_ci(mean, half, 3),
                              "-" if boot is None else f"[{boot[0]:.3f}, {boot[1]:.3f}]", fmt(p, 3), verdict])
            if better and mean is not None:
                figure_data[(key, policy)] = (mean, half or 0.0)

    # Interventions that were false alarms (the neighbour did not change lanes within the horizon).
    alarm_rows = []
    for policy in arms[1:]:
        total = sum(len(runs[n][policy][0]["interventions"]) for n in names)
        false = sum(1 for n in names for i in runs[n][policy][0]["interventions"] if not i["cause_changed_lanes"])
        steps = sum(runs[n][policy][0]["steps_intervening"] for n in names)
        alarm_rows.append([policy, total, false, fmt(100.0 * false / total, 1) if total else "-", f"{steps / 10:.1f}"])

    # Figure: paired differences with their 95 % CI, one row per metric with a direction, both policies in each.
    labels = [m for m in METRICS if m[3]]
    fig, axes = plt.subplots(len(labels), 1, figsize=(7, (0.45 + 0.3 * len(arms)) * len(labels) + 0.6), squeeze=False)
    for ax, (key, label, unit, _) in zip(axes.flat, labels):
        lim = 1e-3
        for y, policy in enumerate(arms[1:]):
            entry = figure_data.get((key, policy))
            if entry is None:
                continue
            mean, half = entry
            ax.errorbar([mean], [y], xerr=[[half], [half]], fmt="o", capsize=5, color=f"C{y}")
            lim = max(lim, abs(mean) + half)
        ax.axvline(0, color="grey", lw=1)
        ax.set_yticks(range(len(arms) - 1), arms[1:], fontsize=8)
        ax.set_ylim(-0.6, len(arms) - 1.4)
        ax.set_xlim(-1.3 * lim, 1.3 * lim)
        ax.set_title(f"{label} ({unit or 'count'})", fontsize=8, loc="left")
        ax.tick_params(axis="x", labelsize=7)
    fig.suptitle("Policy minus default ego, per run: mean and 95 % t interval", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "paired_differences.png", dpi=110)
    plt.close(fig)

    wall = [float(runs[n][p][1].get("seconds", 0) or 0) for n in names for p in arms]
    base_wall = sum(float(runs[n][p][1].get("seconds", 0) or 0) for n in names for p in POLICIES)
    loads = sorted({runs[n][p][1].get("load", "") for n in names for p in arms} - {""})
    run_commits = sorted({runs[n][p][1].get("commit", "") for n in names for p in arms} - {""})
    built = sorted({runs[n][p][1].get("binary_built", "") for n in names for p in arms} - {""})
    ego_arrivals = {p: sum(1 for n in names if runs[n][p][0]["arrived_s"] is not None) for p in arms}

    extra_text = "".join(f"- **{a}**: the prediction ego with cut-in threshold {a.split('-', 1)[1]} instead of the "
                         f"study's threshold.\n" for a in extras)
    notes = ""
    if args.notes and Path(args.notes).exists():
        notes = Path(args.notes).read_text()
    text = f"""# Prediction-aware ego vs default vs oracle (issue #12, "closing the loop")

Made by `{args.command}` (report at commit `{args.commit}`; replays run at {', '.join(run_commits) or '-'}, actseq
built {', '.join(built) or '-'}); {len(names)} runs, each replayed with the {len(arms)} ego arms
on the same scenario, seed and ego ({len(names) * len(arms)} replays, {sum(wall) / 60:.1f} min of wall time in all, of which
{base_wall / 60:.1f} min for the three policies,
load averages at the starts between {loads[0] if loads else '-'} and {loads[-1] if loads else '-'}).

Settings: {args.settings}

- **default**: SUMO's own driver drives the ego (the replay only watches it).
- **prediction**: every 0.5 s the network (results/models/cpu) predicts 30 x 5 action probabilities for the
  vehicles within 50 m of the ego from the noisy recording so far; a neighbour ahead in an adjacent lane (same edge,
  lane index +-1, rear bumper at most 50 m ahead) whose max over the coming steps of p(change toward the ego's lane)
  is >= the threshold makes the ego ramp its speed down (at most 1.5 m/s^2, SUMO's slowDown, re-issued every step)
  to the speed at which the gap at the end of the 3 s horizon equals the target time gap; otherwise SUMO drives.
- **oracle**: the same controller fed with the truth instead of predictions: probability 1 for a vehicle one of
  whose lane changes in the **default** replay of the same run overlaps [now, now + 3 s]. The future of a closed
  loop depends on the ego, so this is an approximation: the two replays are identical until the oracle ego first
  deviates, and drift apart afterwards ("false alarms" below counts openings for vehicles that then did not change
  lanes in the oracle's own replay).
{extra_text}
Metrics per run, ego only: hard-braking events (maximal runs of steps with acceleration < -3 m/s^2), strongest
deceleration, minimum time gap (bumper-to-bumper gap to SUMO's leader / ego speed, while the ego moves >= 2 m/s),
the same in the 3 s after each cut-in (a new leader that finished a lane change at most 1 s before), time spent
below a 1 s time gap, travel time (first step on the road to arrival; runs where the ego did not arrive within the
simulated time are left out of that row: arrivals {', '.join(f"{p} {ego_arrivals[p]}" for p in arms)} of
{len(names)}).

## Per policy (mean ± 95 % t half width over runs)

{markdown_table(["metric"] + arms, policy_rows)}
## Paired differences against the default ego

Policy minus default, per run, then mean ± 95 % t half width, a percentile bootstrap interval and the paired t
test's p value; "better" / "worse" only where the t interval excludes 0.

{markdown_table(["metric", "policy", "runs", "mean difference", "bootstrap 95 %", "p", "reading"], diff_rows)}
![paired differences](paired_differences.png)

## Gap openings

{markdown_table(["policy", "openings", "false alarms", "false alarm %", "seconds intervening"], alarm_rows)}
## Reading

What the intervals say, metric by metric (computed):

{chr(10).join(readings)}

{notes}

## Runs

`runs.csv`: one row per run and policy (ego, arrival, false alarms, every metric, wall seconds).
"""
    (out / "README.md").write_text(text)


if __name__ == "__main__":
    main()
