#!/usr/bin/env python3
"""Summary of the predictor arms' replays (results/closed_loop/arms/run.sh): per arm the open-loop scores against
the SUMO truth (mAP, anticipation, the open-loop companions at the hysteresis thresholds) and the ego's closed-loop
metrics under the prediction policy; copies each arm's small files (metrics.json, ego.json, report.md,
open_loop.png) next to this script and draws arms_open_loop.png (median lead against false alarms per
vehicle-hour, lane changes, every arm).

Usage: summarise.py RUNS_DIR RESULTS_DIR
"""
import json
import os
import shutil
import sys

ARMS = ["network", "map-heuristic", "knn", "cruise"]


def fmt(value, spec=".2f", none="-"):
    return none if value is None else format(value, spec)


def main():
    runs, results = sys.argv[1], sys.argv[2]
    rows = {}
    for arm in ARMS:
        folder = os.path.join(runs, arm)
        if not os.path.isfile(os.path.join(folder, "metrics.json")):
            continue
        with open(os.path.join(folder, "metrics.json")) as f:
            metrics = json.load(f)
        with open(os.path.join(folder, "ego.json")) as f:
            ego = json.load(f)
        os.makedirs(os.path.join(results, arm), exist_ok=True)
        for name in ("metrics.json", "ego.json", "report.md", "open_loop.png"):
            shutil.copyfile(os.path.join(folder, name), os.path.join(results, arm, name))
        rows[arm] = (metrics, ego)
    summary = {}
    md = ["| arm | predictor | mAP SUMO % | predictions | lane changes anticipated | flicker /veh-s | "
          "interventions | unnecessary | cut-ins | hard braking | min gap after cut-in s | travel time s | "
          "wall s | RTF |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lead_rows = ["| arm | class | rule | events | detected | median lead | false alarms | per veh-h | toggles /veh-s |",
                 "|---|---|---|---|---|---|---|---|---|"]
    for arm, (m, e) in rows.items():
        em = e["metrics"]
        ol = m["open_loop"]
        lc = m["anticipation"]["lane_changes"]
        summary[arm] = {"model_name": m["model_name"], "mean_ap_sumo": m["sumo_truth"].get("mean_ap"),
                        "predictions": m["counts"]["predictions"], "anticipation_lane_changes": lc,
                        "flicker_per_vehicle_s": ol["flicker"]["per_vehicle_s"], "ego": em,
                        "open_loop": {c: {k: ol["classes"][c][k] for k in ("at_on", "at_off", "hysteresis")}
                                      for c in ol["classes"]},
                        "wall_s": m["speed"]["wall_s"], "real_time_factor": m["speed"]["real_time_factor"]}
        mean_ap = m["sumo_truth"].get("mean_ap")
        md.append(f"| {arm} | {m['model_name']} | {fmt(None if mean_ap is None else 100 * mean_ap, '.1f')} | "
                  f"{m['counts']['predictions']} | {lc['anticipated']} of {lc['observed']} | "
                  f"{ol['flicker']['per_vehicle_s']:.3f} | {em['interventions']} | {em['unnecessary_interventions']} | "
                  f"{em['cut_ins']} | {em['hard_braking_events']} | {fmt(em['min_time_gap_after_cut_in_s'])} | "
                  f"{fmt(em['travel_time_s'], '.1f')} | {m['speed']['wall_s']:.0f} | "
                  f"{m['speed']['real_time_factor']:.2f} |")
        h = ol["hysteresis"]
        for c in ("ll", "lr"):
            for rule, key in ((f"p >= {h['on']}", "at_on"), (f"p >= {h['off']}", "at_off"),
                              (f"hysteresis {h['on']}/{h['off']}", "hysteresis")):
                a = ol["classes"][c][key]
                lead_rows.append(f"| {arm} | {c} | {rule} | {a['events']} | {a['detected']} | "
                                 f"{fmt(a['median_lead_s'])} | {a['false_alarms']} | "
                                 f"{a['false_alarms_per_vehicle_hour']:.0f} | {a['toggles_per_vehicle_s']:.3f} |")
    with open(os.path.join(results, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2, sort_keys=True)
        f.write("\n")
    with open(os.path.join(results, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n\n" + "\n".join(lead_rows) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("summarise: no matplotlib, no figure", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, c in zip(axes, ("ll", "lr")):
        for arm, (m, _) in rows.items():
            sweep = m["open_loop"]["classes"][c]["sweep"]
            xs = [a["false_alarms_per_vehicle_hour"] for a in sweep if a["median_lead_s"] is not None]
            ys = [a["median_lead_s"] for a in sweep if a["median_lead_s"] is not None]
            ax.plot(xs, ys, marker="o", markersize=3, label=arm)
        ax.set_title(f"{c}: thresholds 0.05-0.95")
        ax.set_xlabel("false alarms per vehicle-hour")
        ax.set_ylabel("median lead time (s)")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(results, "arms_open_loop.png"), dpi=110)


if __name__ == "__main__":
    main()
