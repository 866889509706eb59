#!/usr/bin/python3
"""The report of a closed-loop study (scripts/closed_loop_study.py report): summary.json, report.md, runs.csv and
figures/ from the finished tasks' ego.json files.

summary.json: per arm per metric mean and 95 % interval (cluster bootstrap), paired differences against the reference
arm (mean, bootstrap 95 % interval, sign-flip and Student's p; scripts/closed_loop_check.py's statistics), the primary
metric's name, the oracle-vs-default check (p < 0.01 on the primary metric, the oracle better), the degraded-oracle
sweeps with the placed arms (the network) on them, and the issue's target per placed arm (share of the default-to-
oracle gap closed, travel-time cost, share of unnecessary interventions). It holds no times and no machine paths: the
same runs give the same bytes. report.md adds the commands, the machine load and the wall times from task.json.
"""
import csv
import json
import subprocess
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import closed_loop_check as check  # noqa: E402

TARGET_GAP_SHARE = 0.5  # issue #21: close at least half of the default-to-oracle gap on the primary metric
TARGET_TRAVEL_COST = 0.02  # at no more than 2 % travel-time cost
TARGET_UNNECESSARY_SHARE = 0.25  # with at most a quarter of the interventions unnecessary
# The metrics report.md and the figures show (summary.json has them all), after the primary metric.
SHOWN_METRICS = ["score", "collisions", "hard_braking_events", "hard_braking_at_cut_ins", "time_below_ttc_s",
                 "min_ttc_s", "min_time_gap_after_cut_in_s", "time_below_1s_gap_s", "travel_time_s",
                 "time_uncomfortable_s", "cut_ins", "interventions", "unnecessary_interventions"]


def load_runs(study, tasks):
    """closed_loop_check's {run: {"cluster", "arms"}} from the tasks' folders, and the TTC threshold."""
    runs, threshold, threshold_task = {}, None, None
    for task in tasks:
        values, file_threshold, seen_s = check.read_ego(study.task_dir(task) / "ego.json")
        if threshold is None:
            threshold, threshold_task = file_threshold, task
        elif file_threshold != threshold:
            raise check.CheckError(f"{study.task_dir(task)}/ego.json: TTC threshold {file_threshold} s, but "
                                   f"{threshold} s in {threshold_task.name}")
        run = runs.setdefault(task.run_id, {"cluster": task.cluster, "arms": {}})
        run["arms"][task.arm] = {"values": values, "seen_s": seen_s}
    return runs, threshold


def interpolate_crossing(points, level):
    """The smallest degradation at which the sweep curve (value, mean difference) reaches `level`, by linear
    interpolation between neighbouring points; None when it never does within the sweep."""
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if (y0 - level) * (y1 - level) <= 0 and y0 != y1:
            return x0 + (level - y0) * (x1 - x0) / (y1 - y0)
        if y0 == level:
            return x0
    return points[-1][0] if points and points[-1][1] == level else None


def oracle_arm_of(spec, decision):
    """The undegraded oracle of one decision option set ("policies" in the spec; "" when the spec has none)."""
    return spec["oracle_arm"] + (f".{decision}" if decision else "")


def oracle_checks(spec, arm_specs, summary):
    """{decision: the oracle check of that decision's oracle arm} for every decision the arms use."""
    # The reference arm is never crossed with the policies: its "" is not a decision of the study's.
    decisions = sorted({a.get("_decision", "") for name, a in arm_specs.items() if name != spec["reference_arm"]})
    out = {}
    for decision in decisions:
        oracle = oracle_arm_of(spec, decision)
        found = check.oracle_check(summary["arms"], oracle, spec["primary_metric"], spec["better"])
        out[decision] = found or {"arm": oracle, "metric": spec["primary_metric"], "passes": False,
                                  "why": f"no arm {oracle} with the primary metric in two or more clusters"}
    return out


def sweeps(spec, arm_specs, summary):
    """{axis: {"points": [...], "placed": {arm: {...}}}} for arms with "sweep": {"axis", "value"}; one sweep per axis
    and decision option set (a sweep never mixes policies; its undegraded point is its own decision's oracle)."""
    primary, reference = spec["primary_metric"], spec["reference_arm"]
    rows = summary["arms"]
    better = summary["primary_better"]
    groups = {}
    for name, arm in arm_specs.items():
        if "sweep" in arm and primary in rows.get(name, {}):
            decision = arm.get("_decision", "")
            groups.setdefault((arm["sweep"]["axis"], decision), []).append((float(arm["sweep"]["value"]), name))
    out = {}
    for (axis, decision), members in sorted(groups.items()):
        oracle = oracle_arm_of(spec, decision)
        if oracle in rows and primary in rows[oracle] and all(v != 0 for v, _ in members):
            members.append((0.0, oracle))  # the undegraded oracle starts every sweep
        members.sort()
        points = [{"value": v, "arm": a, "mean_difference": rows[a][primary]["mean_difference"],
                   "bootstrap_95": rows[a][primary]["bootstrap_95"], "p_sign_flip": rows[a][primary]["p_sign_flip"]}
                  for v, a in members]
        curve = [(p["value"], p["mean_difference"]) for p in points]
        # Issue #21: the metric must get worse as the oracle degrades (each step no better than the one before).
        steps = [y1 - y0 for (_, y0), (_, y1) in zip(curve, curve[1:])]
        worsens = bool(steps) and better in {"lower", "higher"} and all(
            (d >= 0 if better == "lower" else d <= 0) for d in steps)
        starts_at_oracle = bool(points) and points[0]["arm"] == oracle
        placed = {}
        for name, arm in arm_specs.items():
            if not arm.get("place_on_sweep") or arm.get("_decision", "") != decision or primary not in rows.get(name, {}):
                continue
            level = rows[name][primary]["mean_difference"]
            placed[name] = {"mean_difference": level, "bootstrap_95": rows[name][primary]["bootstrap_95"],
                            **placement(curve, level, better, worsens, starts_at_oracle)}
        out[axis if not decision else f"{axis} [{decision}]"] = {
            "metric": primary, "reference": reference, "decision": decision, "points": points,
            "worsens_monotonically": worsens, "placed": placed}
    return out


def placement(curve, level, better, worsens, starts_at_oracle):
    """Where an arm's mean difference lies on a sweep: the degradation it equals only on a curve that gets worse at
    every step (elsewhere a crossing means nothing), and said so when the arm beats the undegraded oracle."""
    is_better = (lambda a, b: a < b) if better == "lower" else (lambda a, b: a > b)
    if starts_at_oracle and is_better(level, curve[0][1]):
        return {"equivalent_degradation": None, "where": "better than the undegraded oracle"}
    if not worsens:
        return {"equivalent_degradation": None,
                "where": "not placed: the sweep does not get worse at every step of degradation"}
    crossing = interpolate_crossing(curve, level)
    if crossing is not None:
        return {"equivalent_degradation": crossing, "where": "on the sweep"}
    return {"equivalent_degradation": None,
            "where": "better than every oracle of the sweep" if is_better(level, curve[0][1])
            else "worse than every oracle of the sweep"}


def targets(spec, arm_specs, summary, runs):
    """Issue #21's target for every placed arm (and every prediction arm when none is placed). The share of the
    default-to-oracle gap means something only where the oracle check passes: otherwise the gap is noise."""
    primary = spec["primary_metric"]
    rows = summary["arms"]
    chosen = [n for n, a in arm_specs.items() if a.get("place_on_sweep")] or \
             [n for n, a in arm_specs.items() if a.get("policy", "prediction") == "prediction"]
    out = {}
    for name in chosen:
        row = rows.get(name, {}).get(primary)
        decision = arm_specs[name].get("_decision", "")
        oracle = oracle_arm_of(spec, decision)
        if row is None or primary not in rows.get(oracle, {}):
            continue
        check_passes = bool(summary.get("oracle_checks", {}).get(decision, {}).get("passes"))
        oracle_gap = rows[oracle][primary]["mean_difference"]
        low, high = row["bootstrap_95"]
        share = row["mean_difference"] / oracle_gap if oracle_gap != 0 and check_passes else None
        travel = rows[name].get("travel_time_s")
        cost = travel["mean_difference"] / travel["reference_mean"] if travel and travel["reference_mean"] else None
        started = sum(r["arms"][name]["values"].get("interventions") or 0 for r in runs.values() if name in r["arms"])
        unnecessary = sum(r["arms"][name]["values"].get("unnecessary_interventions") or 0
                          for r in runs.values() if name in r["arms"])
        unnecessary_share = unnecessary / started if started else None
        meets = (check_passes and share is not None and share >= TARGET_GAP_SHARE and (low > 0 or high < 0)
                 and check.improves(primary, row["mean_difference"], spec["better"])
                 and cost is not None and cost <= TARGET_TRAVEL_COST
                 and (unnecessary_share is None or unnecessary_share <= TARGET_UNNECESSARY_SHARE))
        out[name] = {"oracle_arm": oracle, "oracle_check_passes": check_passes,
                     "gap_closed_share": None if share is None else share + 0.0,
                     "primary_interval_excludes_0": low > 0 or high < 0,
                     "travel_time_cost_share": cost, "travel_time_censored": (travel or {}).get("filled"),
                     "interventions": started, "unnecessary_interventions": unnecessary,
                     "unnecessary_share": unnecessary_share, "meets_target": meets}
    return out


def build_summary(study, tasks, missing):
    spec = study.spec
    runs, threshold = load_runs(study, tasks)
    if not runs:
        raise check.CheckError(f"{study.dir}: no finished task")
    summary = check.compare(runs, threshold, spec["reference_arm"], spec["primary_metric"], spec["oracle_arm"],
                            int(spec["resamples"]), better=spec["better"])
    order = [name for name, *_ in study.arms]  # the spec's order, not the alphabet's
    for part in ("means", "arms"):
        summary[part] = {a: summary[part][a] for a in sorted(summary[part], key=lambda a: (a not in order,
                                                                                         order.index(a) if a in order else a))}
    arm_specs = {}
    for name, policy, options, model, arm in study.arms:
        arm_specs[name] = {**arm, "policy": policy}
    checks = oracle_checks(spec, arm_specs, summary)
    summary["oracle_checks"] = checks
    if len(checks) == 1:
        summary["oracle_check"] = next(iter(checks.values()))
    else:  # a study of several decisions is a benchmark for those whose oracle check passes
        summary["oracle_check"] = {"metric": spec["primary_metric"], "passes": all(c["passes"] for c in checks.values()),
                                   "why": "per decision: " + ", ".join(f"{d} {'passes' if c['passes'] else 'fails'}"
                                                                       for d, c in checks.items())}
    result = {"study": spec["name"], "primary_metric": spec["primary_metric"], "tasks": len(tasks) + missing,
              "tasks_missing": missing,
              "arms_run": {name: {"policy": policy, "options": options, "model": portable_path(model)}
                           for name, policy, options, model, _ in study.arms},
              **summary}
    result["sweeps"] = sweeps(spec, arm_specs, summary)
    result["targets"] = targets(spec, arm_specs, summary, runs)
    return result, runs


def portable_path(path):
    """A model path as summary.json keeps it: relative to the repository when inside it (no paths of this machine)."""
    if not path:
        return path
    resolved = Path(path).resolve()
    return str(resolved.relative_to(study_root())) if resolved.is_relative_to(study_root()) else Path(path).name


def interval(pair, digits=3, sign=False):
    if not pair:
        return "-"
    f = f"{{:{'+' if sign else ''}.{digits}f}}"
    return f"[{f.format(pair[0])}, {f.format(pair[1])}]"


def shown_metrics(summary):
    primary = summary["primary_metric"]
    present = {k for rows in summary["means"].values() for k in rows}
    return [primary] + [k for k in SHOWN_METRICS if k in present and k != primary]


def figure_means(summary, path):
    keys = shown_metrics(summary)[:9]
    arms = list(summary["means"])
    columns = 3
    rows = (len(keys) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 0.35 * len(arms) * rows + 1.6 * rows),
                             squeeze=False)
    for ax, key in zip(axes.flat, keys):
        for y, arm in enumerate(arms):
            m = summary["means"][arm].get(key)
            if m is None:
                continue
            low, high = m["ci95"] or (m["mean"], m["mean"])
            colour = "tab:red" if key == summary["primary_metric"] else "tab:blue"
            ax.errorbar(m["mean"], y, xerr=[[m["mean"] - low], [high - m["mean"]]], fmt="o", color=colour, capsize=3)
        ax.set_yticks(range(len(arms)))
        ax.set_yticklabels(arms, fontsize=8)
        ax.invert_yaxis()
        ax.set_title(check.label_of(key) + (" (primary)" if key == summary["primary_metric"] else ""), fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    for ax in list(axes.flat)[len(keys):]:
        ax.axis("off")
    fig.suptitle("per-arm means, 95 % cluster-bootstrap intervals", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_sweeps(summary, path):
    sweep_axes = summary["sweeps"]
    fig, axes = plt.subplots(1, len(sweep_axes), figsize=(5.2 * len(sweep_axes), 4), squeeze=False)
    for ax, (axis, sweep) in zip(axes.flat, sweep_axes.items()):
        xs = [p["value"] for p in sweep["points"]]
        ys = [p["mean_difference"] for p in sweep["points"]]
        lows = [p["mean_difference"] - p["bootstrap_95"][0] for p in sweep["points"]]
        highs = [p["bootstrap_95"][1] - p["mean_difference"] for p in sweep["points"]]
        ax.errorbar(xs, ys, yerr=[lows, highs], fmt="o-", color="black", capsize=3, label="oracle, degraded")
        ax.axhline(0, color="grey", lw=1, ls=":", label=f"{sweep['reference']} (reference)")
        for k, (name, placed) in enumerate(sweep["placed"].items()):
            colour = f"C{k}"
            ax.axhline(placed["mean_difference"], color=colour, lw=1.5, ls=["-", "--", "-.", ":"][k % 4], label=name)
            ax.axhspan(*placed["bootstrap_95"], color=colour, alpha=0.15)
            if placed["equivalent_degradation"] is not None:
                ax.plot([placed["equivalent_degradation"]], [placed["mean_difference"]], "x", color=colour, ms=9)
        ax.set_xlabel(axis)
        ax.set_ylabel(f"{sweep['metric']}, arm minus {sweep['reference']}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("degraded-oracle sweep (bootstrap 95 %), the placed arms as lines", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_runs_csv(runs, path):
    keys = sorted({k for r in runs.values() for a in r["arms"].values() for k in a["values"]})
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "cluster", "arm", *keys])
        for run_id, run in sorted(runs.items()):
            for arm, a in sorted(run["arms"].items()):
                writer.writerow([run_id, run["cluster"], arm, *["" if a["values"].get(k) is None else a["values"][k]
                                                                 for k in keys]])


def run_records(study, tasks):
    records = []
    for task in tasks:
        try:
            records.append(json.loads((study.task_dir(task) / "task.json").read_text()))
        except (OSError, json.JSONDecodeError):
            pass
    return records


def write_markdown(study, summary, records, path):
    spec = study.spec
    primary = summary["primary_metric"]
    lines = [f"# Closed-loop study `{spec['name']}`", ""]
    if spec.get("description"):
        lines += [spec["description"], ""]
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=study_root(), capture_output=True,
                            text=True).stdout.strip() or "unknown"
    walls = [r["wall_s"] for r in records if "wall_s" in r]
    loads = [r["load_at_start"][0] for r in records if "load_at_start" in r]
    shown_dir = study.dir.relative_to(study_root()) if study.dir.is_relative_to(study_root()) else study.dir
    binary = study.actseq.relative_to(study_root()) if study.actseq.is_relative_to(study_root()) else study.actseq
    lines += ["```", f"/usr/bin/python3 scripts/closed_loop_study.py run {spec['_path']} --out {shown_dir} "
              f"--actseq {binary}",
              "```", "",
              f"Report made {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} at commit {commit}. "
              f"{summary['runs']} runs (scenario x seed x ego) in {summary['clusters']} clusters (scenario x seed), "
              f"{summary['tasks']} replays" + (f", **{summary['tasks_missing']} not done (partial report)**"
                                               if summary["tasks_missing"] else "") + "."]
    if walls:
        lines += [f"Replay wall time {sum(walls):.0f} s in all, {sum(walls) / len(walls):.1f} s per replay; 1-minute "
                  f"load average at their starts {min(loads):.1f} to {max(loads):.1f} (2 cores)."]
    lines += ["", "## Arms", "", "| arm | policy | model | options |", "| :-- | :-- | :-- | :-- |"]
    for name, arm in summary["arms_run"].items():
        lines.append(f"| {name} | {arm['policy']} | {arm['model'] or '-'} | `{' '.join(arm['options']) or '-'}` |")
    lines += ["", "## Oracle check", ""]
    for decision, check_row in summary["oracle_checks"].items():
        label = f"Decision `{decision}`: " if decision else ""
        if "p_sign_flip" in check_row:
            lines.append(f"{label}primary metric `{primary}` ({summary['primary_better']} is better): "
                         f"{check_row['arm']} minus {summary['reference']} {check_row['mean_difference']:+.3f} over "
                         f"{check_row['n']} runs ({check_row['clusters']} clusters), sign-flip p = "
                         f"{check_row['p_sign_flip']:.4f}: **{'passes' if check_row['passes'] else 'fails'}** (needs "
                         "p < 0.01 with the oracle better).")
        else:
            lines.append(f"{label}**fails**: {check_row['why']}.")
        lines.append("")
    lines.append("The oracle knows the lane changes of the reference (default-policy) run of its scenario, seed and "
                 "ego; once it intervenes its own traffic can diverge from that run, so its knowledge is exact only "
                 "until its first intervention.")
    keys = shown_metrics(summary)
    lines += ["", "## Per-arm means (95 % cluster-bootstrap intervals)", "",
              "| metric | " + " | ".join(summary["means"]) + " |", "| :-- |" + " --: |" * len(summary["means"])]
    for key in keys:
        cells = []
        for arm in summary["means"]:
            m = summary["means"][arm].get(key)
            note = f" ({m['filled']} {'censored' if key == 'travel_time_s' else 'capped'})" if m and m["filled"] else ""
            cells.append("-" if m is None else f"{m['mean']:.3f} {interval(m['ci95'], 2)}{note}")
        lines.append(f"| {check.label_of(key)} | " + " | ".join(cells) + " |")
    lines += ["", f"## Paired differences, arm minus {summary['reference']}", "",
              "Mean of the per-run differences, bootstrap 95 % interval over clusters, sign-flip p; missing values "
              f"are capped (TTC at {summary['ttc_cap_s']} s, time gaps at {summary['gap_cap_s']} s) or censored "
              "(travel time of an ego that did not arrive: the time it was seen), never dropped.", "",
              "| metric | arm | n | reference | arm | difference | 95 % | p |", "| :-- | :-- | --: | --: | --: | --: | :-- | --: |"]
    headline = [k for k in (primary, "score", "travel_time_s", "unnecessary_interventions") if k in keys]
    lines += paired_rows(summary, headline, summary["arms"])
    for arm, rows in summary["arms"].items():
        lines += ["", f"<details><summary>{arm}: every metric</summary>", "",
                  "| metric | arm | n | reference | arm | difference | 95 % | p |",
                  "| :-- | :-- | --: | --: | --: | --: | :-- | --: |"]
        lines += paired_rows(summary, list(rows), {arm: rows}) + ["", "</details>"]
    if summary["sweeps"]:
        lines += ["", "## Degraded-oracle sweep", "", "![sweep](figures/degraded_sweep.png)", ""]
        for axis, sweep in summary["sweeps"].items():
            lines += [f"**{axis}** ({sweep['metric']}, arm minus {sweep['reference']}; the metric "
                      f"{'gets' if sweep['worsens_monotonically'] else 'does not get'} worse at every step of "
                      "degradation):", "",
                      "| value | arm | difference | 95 % | p |", "| --: | :-- | --: | :-- | --: |"]
            lines += [f"| {p['value']:g} | {p['arm']} | {p['mean_difference']:+.3f} | "
                      f"{interval(p['bootstrap_95'], 3, True)} | {p['p_sign_flip']:.4f} |" for p in sweep["points"]]
            for name, placed in sweep["placed"].items():
                lines.append(f"\n{name}: {placed['mean_difference']:+.3f} {interval(placed['bootstrap_95'], 3, True)}, "
                             + placement_words(placed, axis))
            lines.append("")
    if summary["targets"]:
        lines += ["", "## Target (issue #21)", "",
                  "The share of the default-to-oracle gap is shown only where the oracle check of the arm's decision "
                  "passes (elsewhere the gap is noise). A travel time of an ego that did not arrive is censored at the "
                  "time it was seen: with censored runs the cost is a bound, not a value.", "",
                  "| arm | gap closed | interval excludes 0 | travel-time cost (censored ref / arm) | "
                  "unnecessary / interventions | meets |",
                  "| :-- | --: | :-- | --: | --: | :-- |"]
        for name, t in summary["targets"].items():
            censored = t.get("travel_time_censored") or {}
            cost = "-" if t["travel_time_cost_share"] is None else \
                f"{100 * t['travel_time_cost_share']:+.1f} % ({censored.get('reference', 0)} / {censored.get('arm', 0)})"
            share = "- (oracle check fails)" if not t["oracle_check_passes"] else \
                "-" if t["gap_closed_share"] is None else f"{100 * t['gap_closed_share'] + 0.0:.0f} %"
            lines.append(f"| {name} | {share} | {'yes' if t['primary_interval_excludes_0'] else 'no'} | {cost} | "
                         f"{t['unnecessary_interventions']} / {t['interventions']} | "
                         f"{'yes' if t['meets_target'] else 'no'} |")
    lines += ["", "## Figures", "", "![means](figures/arm_means.png)", "",
              "Files: `summary.json` (every number above and every metric), `runs.csv` (one row per run and arm), "
              "`runs/<run>/<arm>/` (the replays, `task.json` their commands, inputs and wall times).", ""]
    path.write_text("\n".join(lines))


def placement_words(placed, axis):
    where = placed["equivalent_degradation"]
    return f"as good as the oracle at {axis} = {where:.2f}" if where is not None else placed["where"]


def paired_rows(summary, keys, arms):
    rows_out = []
    for key in keys:
        for arm, rows in arms.items():
            row = rows.get(key)
            if row is None:
                continue
            filled = row.get("filled") or {}
            note = "" if not (filled.get("reference") or filled.get("arm")) else \
                f" ({'censored' if key == 'travel_time_s' else 'capped'}: {filled['reference']} / {filled['arm']})"
            rows_out.append(f"| {check.label_of(key)} | {arm} | {row['n']}{note} | {row['reference_mean']:.3f} | "
                            f"{row['arm_mean']:.3f} | {row['mean_difference']:+.3f} | "
                            f"{interval(row['bootstrap_95'], 3, True)} | {row['p_sign_flip']:.4f} |")
    return rows_out


def study_root():
    return Path(__file__).resolve().parents[1]


def write_report(study, tasks, missing):
    summary, runs = build_summary(study, tasks, missing)
    figures = study.dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    (study.dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    write_runs_csv(runs, study.dir / "runs.csv")
    figure_means(summary, figures / "arm_means.png")
    if summary["sweeps"]:
        figure_sweeps(summary, figures / "degraded_sweep.png")
    write_markdown(study, summary, run_records(study, tasks), study.dir / "report.md")
    return summary
