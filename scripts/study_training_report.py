#!/usr/bin/python3
"""README.md, metrics and figures of studies 3-5 of issue #11 (scripts/study_training.sh): the ablation (Table IV),
the dataset scale (Table V) and the unseen network (leave one scenario out).

Reads WORK/models/<run>/{log.csv,model.json}, WORK/eval/<run>-<scope>/metrics.json and the run records
WORK/<run>.{train,predict}.run and WORK/eval/<run>-<scope>.run; writes results/ablation, results/dataset_scale and
results/unseen_network (README.md, metrics.csv, figures, the configs and metrics.json of every run). A run that has
not finished yet is listed as missing, so the report can be made at any point of the study.
"""
import argparse
import csv
import json
import os
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_prediction_report import markdown_table, percent, points, read_record  # noqa: E402

CLASSES = ["c", "tl", "tr", "ll", "lr"]

# The paper's Table IV (validation mean AP on Argoverse) and Table V.
ABLATION = [  # run, target, social, map, augmentation, paper mAP
    ("ablation-target", True, False, False, True, 0.375),
    ("ablation-target-social", True, True, False, True, 0.490),
    ("ablation-target-map", True, False, True, True, 0.602),
    ("ablation-no-augmentation", True, True, True, False, 0.590),
    ("all", True, True, True, True, 0.614),
]
SCALE = [("all", 100, 1, 0.614), ("scale-50", 50, 2, 0.571), ("scale-10", 10, 10, 0.522), ("scale-5", 5, 20, 0.493)]
HELD_OUT = [("irregular", "loso-irregular"), ("intersection4", "loso-intersection4")]


def write_atomically(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.with_name(path.name + ".tmp").write_text(text)
    os.replace(path.with_name(path.name + ".tmp"), path)


class Work:
    def __init__(self, root):
        self.root = Path(root)

    def metrics(self, run, scope="all"):
        path = self.root / "eval" / f"{run}-{scope}" / "metrics.json"
        return json.loads(path.read_text()) if path.exists() else None

    def log(self, run):
        path = self.root / "models" / run / "log.csv"
        if not path.exists():
            return []
        with path.open() as f:
            return list(csv.DictReader(f))

    def model(self, run):
        path = self.root / "models" / run / "model.json"
        return json.loads(path.read_text()) if path.exists() else {}

    def train_minutes(self, run):
        """Wall time of the training, summed over its epochs (resumed ones included), in minutes."""
        log = self.log(run)
        return sum(float(row["seconds"]) for row in log) / 60 if log else None

    def load(self, run):
        return read_record(self.root / f"{run}.train.run").get("load", "-")

    def val_map(self, run):
        log = self.log(run)
        return float(log[-1]["val_mean_ap"]) if log else None

    def copy_run(self, run, dest, scopes=("all",)):
        """The config and the metrics.json of a run into the study folder, for whoever wants more than the table."""
        config = self.root / "configs" / f"{run}.json"
        if config.exists():
            shutil.copyfile(config, dest / "configs" / f"{run}.json")
        for scope in scopes:
            source = self.root / "eval" / f"{run}-{scope}" / "metrics.json"
            if source.exists():
                shutil.copyfile(source, dest / "metrics" / f"{run}-{scope}.json")


def fmt_minutes(value):
    return "-" if value is None else f"{value:.1f}"


def check(flag):
    return "✓" if flag else ""


def ap_cells(metrics):
    return [percent(metrics["ap"][c]) if metrics else "-" for c in CLASSES]


def budget_text(args, work, runs):
    minutes = [work.train_minutes(r) for r in runs]
    done = [m for m in minutes if m is not None]
    return (
        f"Every model is `configs/cpu.json` trained from scratch with seed 1 for {args.epochs} epochs x "
        f"{args.epoch_samples:,} weighted draws ({args.epochs * args.epoch_samples:,} samples; the pretrained model of "
        f"`results/models/cpu` had 12 x 40,000). Training wall time of these {len(done)} runs: "
        f"{sum(done):.0f} min on the shared 2-core VM (per run below, with the load when it started).\n"
    )


def run_commits(work):
    """The commits the study's trainings were made at (from their run records), for the header."""
    commits = sorted({read_record(path).get("commit", "?") for path in work.root.glob("*.train.run")})
    return ", ".join(commits) if commits else "none yet"


def header(args, title, what):
    return (
        f"# {title}\n\n{what}\n\n"
        f"Command: `{args.command}` (trainings made at commit {run_commits(Work(args.work))}, report at "
        f"{args.commit}); dataset `{args.dataset}` (the step-4 SUMO build with the "
        f"step-6 labeler, Table I in `results/models/cpu/table1.md`); load at the end: `{args.load.strip()}`.\n\n"
    )


def ablation(args, work, dest):
    rows, csv_rows = [], []
    for run, target, social, map_, augment, paper in ABLATION:
        m = work.metrics(run)
        val = work.val_map(run)
        rows.append([check(target), check(social), check(map_), check(augment), percent(val),
                     percent(m["mean_ap"]) if m else "-", *ap_cells(m), f"{100 * paper:.1f}",
                     fmt_minutes(work.train_minutes(run)), work.load(run)])
        csv_rows.append([run, target, social, map_, augment, val, m["mean_ap"] if m else None, paper])
        work.copy_run(run, dest)
    text = header(args, "Ablation study (issue #11 study 3, the paper's Table IV)",
                  "Which inputs the network needs: the raster groups of DESIGN.md (target = 1_target and v_target, "
                  "social = 1_other and v_other, map = the lane centrelines m) switched off in the config's "
                  "`raster.inputs`, and the rotation augmentation in `training.augment`.")
    text += budget_text(args, work, [r[0] for r in ABLATION]) + "\n"
    text += markdown_table(
        ["Target", "Social", "Map", "Augm.", "val mAP", "test mAP", *[f"AP {c}" for c in CLASSES],
         "paper (val)", "train min", "load"],
        rows, ["c"] * 4 + ["r"] * 11)
    text += ("\nval mAP: the last epoch's, on 4,000 validation samples (what the paper's table reports); test mAP and "
             "APs: the whole test split, automatic labels, in %. Paper: Argoverse validation mean AP.\n")
    all_m, pairs = work.metrics("all"), []
    for run, *_ in ABLATION[:-1]:
        m = work.metrics(run)
        if m and all_m:
            pairs.append(f"`{run}` {points(m['mean_ap'], all_m['mean_ap'])} points")
    if pairs:
        text += "\nTest mAP against all inputs with augmentation: " + ", ".join(pairs) + ".\n"
    write_csv(dest / "metrics.csv", ["run", "target", "social", "map", "augmentation", "val_mean_ap",
                                     "test_mean_ap", "paper_val_mean_ap"], csv_rows)
    curves(work, [r[0] for r in ABLATION], dest / "validation_curves.png", "Ablation: validation mAP per epoch")
    return text


def dataset_scale(args, work, dest, train_samples):
    rows, csv_rows = [], []
    for run, share, every, paper in SCALE:
        m = work.metrics(run)
        val = work.val_map(run)
        distinct = -(-train_samples // every) if train_samples else None
        rows.append([f"{share} %", every, f"{distinct:,}" if distinct else "-", percent(val),
                     percent(m["mean_ap"]) if m else "-", *ap_cells(m), f"{100 * paper:.1f}",
                     fmt_minutes(work.train_minutes(run)), work.load(run)])
        csv_rows.append([run, share, every, distinct, val, m["mean_ap"] if m else None, paper])
        work.copy_run(run, dest)
    text = header(args, "Dataset scale (issue #11 study 4, the paper's Table V)",
                  "The full model trained on 100, 50, 10 and 5 % of the training split: every N-th sample in index "
                  "order (`actseq train --train-every N`), so the statistics stay those of the whole split; the epoch "
                  "length and the sample weights stay the same, as in the paper, so the smaller sets are seen more "
                  "often.")
    text += budget_text(args, work, [r[0] for r in SCALE]) + "\n"
    text += markdown_table(["Share", "every", "distinct samples", "val mAP", "test mAP",
                            *[f"AP {c}" for c in CLASSES], "paper (val)", "train min", "load"], rows)
    text += ("\nThe SUMO training split's windows start every 1 s along each track (5 s windows: neighbours overlap by "
             "4 s) and every 20th of them still comes from all 80 training runs, so 5 % by skipping keeps more of the "
             "situations than 5 % of the paper's Argoverse clips would.\n")
    write_csv(dest / "metrics.csv", ["run", "share_percent", "train_every", "distinct_train_samples", "val_mean_ap",
                                     "test_mean_ap", "paper_val_mean_ap"], csv_rows)
    scale_figure(work, dest / "mean_ap_by_share.png")
    return text


def unseen_network(args, work, dest):
    rows, csv_rows = [], []
    for scenario, run in HELD_OUT:
        seen = work.metrics("all", scenario)
        unseen = work.metrics(run, scenario)
        for label, m, source in (("trained on all scenarios", seen, "all"), (f"trained without {scenario}", unseen, run)):
            rows.append([scenario, label, m["samples"] if m else "-", percent(m["mean_ap"]) if m else "-",
                         *ap_cells(m), percent(m["top1"]) if m else "-", percent(m["top2"]) if m else "-",
                         fmt_minutes(work.train_minutes(source))])
            csv_rows.append([scenario, source, m["samples"] if m else None, m["mean_ap"] if m else None,
                             m["top1"] if m else None, m["top2"] if m else None])
        if seen and unseen:
            rows.append([scenario, "**difference** (unseen - seen)", "", points(unseen["mean_ap"], seen["mean_ap"]),
                         *[points(unseen["ap"][c], seen["ap"][c]) for c in CLASSES],
                         points(unseen["top1"], seen["top1"]), points(unseen["top2"], seen["top2"]), ""])
        work.copy_run(run, dest, ("all", scenario))
    work.copy_run("all", dest, ("irregular", "intersection4"))
    text = header(args, "Generalisation to an unseen network (issue #11 study 5, leave one scenario out)",
                  "Each held-out scenario type's maps leave training and validation (`actseq train --exclude-maps "
                  "SCENARIO-`); the model is then scored on that scenario's share of the test split (`actseq eval "
                  "--maps SCENARIO-`), beside the model trained on all four scenario types with the same budget. "
                  "Test runs use seeds no training run used, so both models meet new networks of the type; only the "
                  "LOSO model has never seen the type's layout.")
    text += budget_text(args, work, ["all"] + [r for _, r in HELD_OUT]) + "\n"
    text += markdown_table(["Held out", "Model", "test samples", "mAP", *[f"AP {c}" for c in CLASSES], "top-1",
                            "top-2", "train min"], rows)
    text += "\nAutomatic labels; AP and accuracy in %, differences in points.\n"
    write_csv(dest / "metrics.csv", ["scenario", "model", "test_samples", "mean_ap", "top1", "top2"], csv_rows)
    return text


def write_csv(path, header_row, rows):
    with path.with_name(path.name + ".tmp").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header_row)
        writer.writerows(rows)
    os.replace(path.with_name(path.name + ".tmp"), path)


def curves(work, runs, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for run in runs:
        log = work.log(run)
        if log:
            ax.plot([int(r["epoch"]) for r in log], [100 * float(r["val_mean_ap"]) for r in log], marker="o", label=run)
    ax.set_xlabel("epoch")
    ax.set_ylabel("validation mAP (%)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path.with_name(path.stem + ".tmp.png"), dpi=110)
    plt.close(fig)
    os.replace(path.with_name(path.stem + ".tmp.png"), path)


def scale_figure(work, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ours = [(share, work.metrics(run)) for run, share, _, _ in SCALE]
    ours = [(share, 100 * m["mean_ap"]) for share, m in ours if m]
    if ours:
        ax.plot(*zip(*sorted(ours)), marker="o", label="ours, SUMO test mAP")
    ax.plot([s for _, s, _, _ in SCALE], [100 * p for *_, p in SCALE], marker="s", linestyle="--",
            label="paper, Argoverse val mAP")
    ax.set_xscale("log")
    ax.set_xticks([5, 10, 50, 100], ["5", "10", "50", "100"])
    ax.set_xlabel("share of the training split (%)")
    ax.set_ylabel("mAP (%)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path.with_name(path.stem + ".tmp.png"), dpi=110)
    plt.close(fig)
    os.replace(path.with_name(path.stem + ".tmp.png"), path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", required=True, type=Path)
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--epochs", required=True, type=int)
    parser.add_argument("--epoch-samples", required=True, type=int)
    parser.add_argument("--commit", required=True)
    parser.add_argument("--load", required=True)
    parser.add_argument("--command", required=True)
    parser.add_argument("--results", default=Path("results"), type=Path)
    args = parser.parse_args()
    work = Work(args.work)
    manifest = json.loads((Path(args.dataset) / "manifest.json").read_text())
    train_samples = next((s["samples"] for s in manifest.get("splits", []) if s.get("name") == "train"), None)
    for folder, build in (("ablation", lambda d: ablation(args, work, d)),
                          ("dataset_scale", lambda d: dataset_scale(args, work, d, train_samples)),
                          ("unseen_network", lambda d: unseen_network(args, work, d))):
        dest = args.results / folder
        (dest / "configs").mkdir(parents=True, exist_ok=True)
        (dest / "metrics").mkdir(parents=True, exist_ok=True)
        text = build(dest)
        table1 = Path("results/models/cpu/table1.md")  # `actseq dataset stats` of the same dataset
        if table1.exists():
            text += "\n## The dataset (Table I)\n\n" + table1.read_text().replace("## ", "### ").strip() + "\n"
        notes = dest / "notes.md"  # the reading of the numbers, written by a person once the study has run
        if notes.exists():
            text += "\n" + notes.read_text()
        write_atomically(dest / "README.md", text)
        print(f"wrote {dest}/README.md")


if __name__ == "__main__":
    main()
