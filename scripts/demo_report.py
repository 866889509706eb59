#!/usr/bin/python3
"""out/demo/report.md: the main job's results in one page (scripts/demo.sh writes everything it reads).

Reads the demo folder: steps.tsv (wall time per step), sim/ (the recording), check/report.md (the labeler against
SUMO truth), table1.md (the dataset's Table I), eval_{model,knn,map}/metrics.json (the test split) and
replay/metrics.json (the closed-loop replay); links the figures beside them. Standard library only.
"""
import argparse
import json
import os
import platform
from pathlib import Path

CLASSES = ["c", "tl", "tr", "ll", "lr"]


def percent(value):
    return "-" if value is None else f"{100 * value:.1f}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join([":---"] + ["---:"] * (len(header) - 1)) + "|"]
    return "\n".join(lines + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]) + "\n"


def load_json(path):
    return json.loads(path.read_text()) if path.exists() else None


def section(markdown, start, stop):
    """The lines of `markdown` from the heading `start` up to (not including) the heading `stop`."""
    lines, keep = [], False
    for line in markdown.splitlines():
        if line.startswith("#") and start in line:
            keep = True
            continue
        if keep and line.startswith("#") and stop in line:
            break
        if keep:
            lines.append(line)
    return "\n".join(lines).strip() + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demo", required=True, type=Path)
    parser.add_argument("--seconds", required=True, type=float, help="the demo's wall time after the build")
    parser.add_argument("--commit", required=True)
    args = parser.parse_args()
    demo = args.demo
    out = [f"# actseq demo: simulate, label, check, build a dataset, predict, replay\n",
           f"Made by `bash scripts/demo.sh` at commit `{args.commit}` on {platform.node() or 'this machine'} "
           f"({os.cpu_count()} cores, load {' '.join(f'{x:.1f}' for x in os.getloadavg())} at the end): "
           f"**{args.seconds / 60:.1f} min** after the build. No external data: the traffic is SUMO's.\n"]

    steps = [line.split("\t") for line in (demo / "steps.tsv").read_text().splitlines() if "\t" in line]
    out.append("## Steps\n")
    out.append(table(["step", "wall s"], [[title, seconds] for title, seconds in steps]))

    out.append("## 1-2. A SUMO town, recorded with noise and labeled\n")
    manifest = load_json(demo / "sim" / "manifest.json") or {}
    vehicles = manifest.get("vehicles", manifest.get("vehicle_count", "?"))
    out.append(f"`scenarios/grid_town.json`, seed 1, 120 s: {vehicles} vehicles; the lane graph is "
               "[map.png](map.png); every track labeled by `actseq label` into `labels.csv`.\n")

    check = demo / "check" / "report.md"
    if check.exists():
        out.append("## 3. The labeler against SUMO's ground truth\n")
        out.append(section(check.read_text(), "5 s windows", "Whole"))
        out.append("Confusion of the per-step labels at 0.3 m noise: "
                   "[check/confusion_noise_0.3.png](check/confusion_noise_0.3.png); the full report in "
                   "[check/report.md](check/report.md).\n")

    if (demo / "table1.md").exists():
        out.append("## 4. A small dataset (seeds from 1001, runs the pretrained model never saw)\n")
        out.append((demo / "table1.md").read_text().replace("## ", "### ") + "\n")

    rows = []
    for name, label in (("eval_model", "the pretrained network (`results/models/cpu`)"),
                        ("eval_knn", "k-NN, k = 50 (fitted on this dataset's train split)"),
                        ("eval_map", "map heuristic")):
        m = load_json(demo / name / "metrics.json")
        if m:
            rows.append([label, m["samples"], percent(m["mean_ap"]), *[percent(m["ap"][c]) for c in CLASSES],
                         percent(m["top1"]), percent(m["top2"]), percent(m["top3"])])
    if rows:
        out.append("## 5. Prediction on the test split (automatic labels)\n")
        out.append(table(["method", "samples", "mAP", *[f"AP {c}" for c in CLASSES], "top-1", "top-2", "top-3"],
                         rows))
        out.append("\nWhat the network sees: [raster_test0.png](raster_test0.png); precision-recall of the network: "
                   "[eval_model/pr_curves.png](eval_model/pr_curves.png), its top-1 confusion: "
                   "[eval_model/confusion_top1.png](eval_model/confusion_top1.png). The study on the full dataset is "
                   "in `results/prediction/`.\n")

    replay = load_json(demo / "replay" / "metrics.json")
    if replay:
        out.append("## 6. Closed-loop replay: predictions made online, scored against what then happened\n")
        speed, counts = replay.get("speed", {}), replay.get("counts", {})
        rtf = speed.get("real_time_factor")
        out.append(f"`{replay.get('scenario', 'grid_town')}`, seed {replay.get('seed')}, "
                   f"{replay.get('duration_s')} s simulated; every {replay.get('every_s')} s the vehicles within "
                   f"{replay.get('radius_m')} m of the ego (auto) were predicted from their noisy recording up to "
                   f"then (causal filter, no future sample): {counts.get('predictions')} predictions in "
                   f"{counts.get('rounds')} rounds, {counts.get('skipped_short_history')} skipped for less than 2 s "
                   f"of history. Real-time factor "
                   f"**{rtf:.1f}**.\n" if isinstance(rtf, (int, float)) else "real-time factor: see replay/report.md.\n")
        rows = []
        for truth, label in (("sumo_truth", "SUMO truth"), ("labeler", "labeler")):
            t = replay.get(truth)
            if not t:
                continue
            rows.append([label, "0-3 s", percent(t.get("mean_ap")), *[percent(t["ap"].get(c)) for c in CLASSES]])
            for band, b in t.get("by_lead", {}).items():
                rows.append([label, band, percent(b.get("mean_ap")), *[percent(b["ap"].get(c)) for c in CLASSES]])
        out.append(table(["truth", "lead", "mAP", *[f"AP {c}" for c in CLASSES]], rows))
        anticipation = replay.get("anticipation", {})
        lines = []
        for kind in ("lane_changes", "turns"):
            a = anticipation.get(kind)
            if a:
                median = a.get("median_anticipation_s")
                lines.append(f"{kind.replace('_', ' ')}: {a.get('events')} in the run, {a.get('observed')} of them "
                             f"with a prediction in the 3 s before they began, {a.get('anticipated')} anticipated "
                             f"(p >= {anticipation.get('threshold', 0.5)}), median "
                             f"{'-' if median is None else f'{median:.1f} s'} ahead")
        if lines:
            out.append("\nAnticipation: " + "; ".join(lines) + ".\n")
        video = replay.get("video") or {}
        video_path = video.get("path") if isinstance(video, dict) else None
        still = demo / "replay" / "still.png"
        if still.exists():
            out.append("\n![a frame of the replay](replay/still.png)\n")
        out.append(f"\nThe video: `{video_path or 'replay/video.mp4'}` (cars filled with their most likely predicted "
                   "action, ringed in the true one; the ego's neighbours' probability bars on the right). Full "
                   "tables: [replay/report.md](replay/report.md).\n")
    (demo / "report.md.tmp").write_text("\n".join(out))
    os.replace(demo / "report.md.tmp", demo / "report.md")
    print(f"wrote {demo}/report.md")


if __name__ == "__main__":
    main()
