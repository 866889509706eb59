#!/usr/bin/python3
"""README.md, metrics.csv and figures of the prediction study (scripts/study_prediction.sh, issue #11 studies 1-2).

Reads the cached evaluations WORK/eval/<method>-<truth>/metrics.json, the run records WORK/<method>.run and
WORK/eval/<method>-<truth>.run (key=value lines) and WORK/table1.md; writes OUT/README.md, OUT/metrics.csv and copies
the figures of ours and the best k-NN. Standard library only (Debian's /usr/bin/python3).
"""
import argparse
import csv
import json
import os
import shutil
from pathlib import Path

CLASSES = ["c", "tl", "tr", "ll", "lr"]
TRUTHS = {"auto": "automatic labels", "sumo": "SUMO truth"}
TABLE3_MIN_SAMPLES = 10  # the paper's Table III layout
TOP2_TARGET_MIN_SAMPLES = 50  # the top-2 target averages over sequences with at least this many test samples


def read_record(path):
    """key=value lines of a run record; empty when the record is missing."""
    if not path.exists():
        return {}
    return dict(line.rstrip("\n").split("=", 1) for line in path.read_text().splitlines() if "=" in line)


def percent(value):
    return "-" if value is None else f"{100 * value:.1f}"


def points(a, b):
    """a - b in percentage points, signed; '-' when either is missing."""
    if a is None or b is None:
        return "-"
    difference = round(100 * (a - b), 1)
    return f"{difference:+.1f}" if difference else "0.0"  # never "-0.0"


def markdown_table(header, rows, align=None):
    align = align or ["l"] + ["r"] * (len(header) - 1)
    rule = ["---:" if a == "r" else ":---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(rule) + " |"]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def display_name(method, model_dir):
    if method == "random":
        return "Random (training class shares)"
    if method.startswith("knn-"):
        return f"k-NN, k = {method[4:]}"
    if method == "map":
        return "Map heuristic"
    return f"Ours (`{model_dir}`)"


def model_summary(model_dir, content_hash):
    """What model.json says about the training run, and a warning when it trained on another dataset."""
    path = Path(model_dir) / "model.json"
    if not path.exists():
        return "; no model.json."
    info = json.loads(path.read_text())
    text = (f": config `{info.get('config')}`, {info.get('epochs_done')} epochs, seed {info.get('seed')}, "
            f"{info.get('labels')} labels, {info.get('train_seconds', 0) / 60:.0f} min of training on "
            f"{info.get('threads')} threads, validation mAP {percent(info.get('val_mean_ap'))} %.")
    if info.get("dataset_content_hash") != content_hash:
        text += (f" **It was trained on another dataset** (content hash `{info.get('dataset_content_hash')}`): its "
                 "test numbers may include training samples.")
    return text


def sequences_by_count(per_sequence, min_count):
    """Truth sequences with at least min_count samples, most frequent first (ties by name, as the eval's table)."""
    rows = [(name, s) for name, s in per_sequence.items() if s["count"] >= min_count]
    return sorted(rows, key=lambda item: (-item[1]["count"], item[0]))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--work", type=Path, required=True)
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--model", required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--command", required=True)
    parser.add_argument("--commit", required=True)
    parser.add_argument("--load", required=True)
    parser.add_argument("--methods", nargs="+", required=True)
    args = parser.parse_args()

    methods = args.methods
    metrics = {(m, t): json.loads((args.work / "eval" / f"{m}-{t}" / "metrics.json").read_text())
               for m in methods for t in TRUTHS}
    records = {m: read_record(args.work / f"{m}.run") for m in methods}
    eval_records = {(m, t): read_record(args.work / "eval" / f"{m}-{t}.run") for m in methods for t in TRUTHS}
    names = {m: display_name(m, args.model) for m in methods}
    have_model = "model" in methods
    knns = [m for m in methods if m.startswith("knn-")]
    best_knn = max(knns, key=lambda m: metrics[(m, "auto")]["mean_ap"])  # first (smallest k) among equals
    first = metrics[(methods[0], "auto")]

    out = []
    out.append("# Prediction study: Table II and Table III (issue #11, studies 1 and 2)\n")
    out.append(f"Test split of `{args.dataset}` (content hash `{first['content_hash']}`): {first['samples']:,} "
               f"samples, {first['pairs']:,} (sample, future step) pairs. Each method predicts the test split once "
               "and is scored against the automatic labels (what it was fitted or trained on) and against the "
               "simulator's truth.\n")
    out.append(f"- Command: `{args.command}`")
    out.append(f"- Commit: `{args.commit}`")
    out.append(f"- Machine load when the report was written: `{args.load.strip()}`")
    if have_model:
        out.append(f"- Ours: the model in `{args.model}` (`actseq predict` with its config.json and weights.pt)"
                   + model_summary(args.model, first["content_hash"]))
    else:
        out.append(f"- **The model was not available** (no `{args.model}/weights.pt` when this ran): this report has "
                   "the baselines only; the rows of ours, Table III's columns of ours and the targets wait for a "
                   "rerun of the command once the model exists.")
    out.append("")

    out.append("## Runs\n")
    out.append("Wall time of each method's test predictions and of its two evaluations; load average (1, 5, 15 min) "
               "when its predictions started; the commit they were made at and when the actseq binary that made "
               "them was built (cached runs keep theirs).\n")
    rows = []
    for m in methods:
        r = records[m]
        rows.append([names[m], r.get("seconds", "?"), eval_records[(m, "auto")].get("seconds", "?"),
                     eval_records[(m, "sumo")].get("seconds", "?"), r.get("load", "?"), f"`{r.get('commit', '?')}`",
                     r.get("binary_built", "?")])
    out.append(markdown_table(["Method", "Predict s", "Eval auto s", "Eval SUMO s", "Load at start", "Commit",
                               "Binary built"], rows, ["l", "r", "r", "r", "l", "l", "l"]))
    out.append("Prediction commands:\n")
    out += [f"- {names[m]}: `{records[m].get('command', '?')}`" for m in methods]
    out.append("")

    out.append("## The dataset (Table I)\n")
    table1 = (args.work / "table1.md").read_text().strip()
    out.append("\n".join("#" + line if line.startswith("## ") else line for line in table1.splitlines()) + "\n")

    out.append("## Table II: per-step AP in %\n")
    out.append("AP per class over every (test sample, future step) pair, one-vs-rest; mAP is the unweighted mean over "
               "the classes present in the truth.\n")
    for truth, truth_name in TRUTHS.items():
        out.append(f"### Against the {truth_name}\n")
        rows = [[names[m]] + [percent(metrics[(m, truth)]["ap"][c]) for c in CLASSES]
                + [percent(metrics[(m, truth)]["mean_ap"])] for m in methods]
        out.append(markdown_table(["Method"] + CLASSES + ["mAP"], rows))
    out.append("### Loss from the automatic labels to SUMO truth, in points (auto - SUMO)\n")
    out.append("Positive: the method scores lower against the simulator's truth than against the automatic labels it "
               "was fitted or trained on (it learned some of the labeler's errors, or the errors make the truth harder "
               "to predict); negative: higher against the simulator's truth.\n")
    rows = [[names[m]] + [points(metrics[(m, "auto")]["ap"][c], metrics[(m, "sumo")]["ap"][c]) for c in CLASSES]
            + [points(metrics[(m, "auto")]["mean_ap"], metrics[(m, "sumo")]["mean_ap"])] for m in methods]
    out.append(markdown_table(["Method"] + CLASSES + ["mAP"], rows))
    out.append("### Ordered sequences and calibration, totals\n")
    rows = [[names[m], TRUTHS[t]] + [percent(metrics[(m, t)][k]) for k in ("top1", "top2", "top3")]
            + [f"{metrics[(m, t)]['mean_ece']:.4f}"] for m in methods for t in TRUTHS]
    out.append(markdown_table(["Method", "Truth", "Top1 %", "Top2 %", "Top3 %", "Mean ECE"], rows,
                              ["l", "l", "r", "r", "r", "r"]))

    compared = (["model"] if have_model else []) + [best_knn]
    out.append(f"## Table III: top-N ordered-sequence accuracy in %, ours vs the best k-NN ({names[best_knn]})\n")
    out.append(f"The best k-NN by mAP against the automatic labels. Truth sequences with at least {TABLE3_MIN_SAMPLES} "
               "test samples, by count; a truth of more than two actions is always a miss. All sequences are in "
               "the evaluations' sequences.csv.\n")
    for truth, truth_name in TRUTHS.items():
        out.append(f"### Against the {truth_name}\n")
        header = ["Sequence", "Samples"]
        for m in compared:
            label = "Ours" if m == "model" else "k-NN"
            header += [f"{label} top1", f"{label} top2", f"{label} top3"]
        total = ["total", f"{metrics[(best_knn, truth)]['sequences_scored']:,}"]
        for m in compared:
            total += [percent(metrics[(m, truth)][k]) for k in ("top1", "top2", "top3")]
        rows = [total]
        for name, s in sequences_by_count(metrics[(best_knn, truth)]["per_sequence"], TABLE3_MIN_SAMPLES):
            row = [name, f"{s['count']:,}"]
            for m in compared:
                seq = metrics[(m, truth)]["per_sequence"][name]
                row += [percent(seq[k]) for k in ("top1", "top2", "top3")]
            rows.append(row)
        out.append(markdown_table(header, rows))

    out.append("## The issue's targets (test split, automatic labels, ours vs the best k-NN)\n")
    knn = metrics[(best_knn, "auto")]
    heuristic = metrics[("map", "auto")]
    frequent = [name for name, _ in sequences_by_count(knn["per_sequence"], TOP2_TARGET_MIN_SAMPLES)]

    frequent_list = ", ".join(f"`{n}`" for n in frequent)
    decodable = [n for n in frequent if n.count(",") <= 1]  # at most two actions: the others are always a miss

    def mean_top2(m, sequences=frequent):
        return sum(metrics[(m, "auto")]["per_sequence"][n]["top2"] for n in sequences) / len(sequences)

    undecodable_note = (f"{len(frequent) - len(decodable)} of the {len(frequent)} sequences of target 5 have more than "
                        "two actions, a miss for every method; over the other "
                        f"{len(decodable)} the mean top-2 is " + "{}.\n")

    if have_model:
        ours = metrics[("model", "auto")]

        def ratio(c):  # nan (a MISSED target) when a class is absent from the truth
            if ours["ap"][c] is None or knn["ap"][c] is None:
                return float("nan")
            return ours["ap"][c] / knn["ap"][c] if knn["ap"][c] else float("inf")

        targets = [
            ("mAP at least 20 points above the best k-NN", percent(ours["mean_ap"]), percent(knn["mean_ap"]),
             f"{points(ours['mean_ap'], knn['mean_ap'])} points", ours["mean_ap"] >= knn["mean_ap"] + 0.2),
            ("AP of ll at least 3x the best k-NN's", percent(ours["ap"]["ll"]), percent(knn["ap"]["ll"]),
             f"{ratio('ll'):.2f}x", ratio("ll") >= 3),
            ("AP of lr at least 3x the best k-NN's", percent(ours["ap"]["lr"]), percent(knn["ap"]["lr"]),
             f"{ratio('lr'):.2f}x", ratio("lr") >= 3),
            ("Top-1 total at least the best k-NN's", percent(ours["top1"]), percent(knn["top1"]),
             f"{points(ours['top1'], knn['top1'])} points", ours["top1"] >= knn["top1"]),
            (f"Mean top-2 over the {len(frequent)} sequences with >= {TOP2_TARGET_MIN_SAMPLES} test samples at least "
             "20 points above the best k-NN's", percent(mean_top2("model")), percent(mean_top2(best_knn)),
             f"{points(mean_top2('model'), mean_top2(best_knn))} points",
             mean_top2("model") >= mean_top2(best_knn) + 0.2),
            ("mAP above the map heuristic's", percent(ours["mean_ap"]), f"{percent(heuristic['mean_ap'])} (map)",
             f"{points(ours['mean_ap'], heuristic['mean_ap'])} points", ours["mean_ap"] > heuristic["mean_ap"]),
        ]
        rows = [[i + 1, what, o, k, diff, "**MET**" if ok else "**MISSED**"]
                for i, (what, o, k, diff, ok) in enumerate(targets)]
        out.append(markdown_table(["#", "Target", "Ours", "Best k-NN", "Difference", "Result"], rows,
                                  ["r", "l", "r", "r", "r", "l"]))
        met = sum(1 for *_, ok in targets if ok)
        out.append(f"{met} of {len(targets)} targets met. The sequences of target 5: {frequent_list}. "
                   + undecodable_note.format(f"{percent(mean_top2('model', decodable))} for ours and "
                                             f"{percent(mean_top2(best_knn, decodable))} for the best k-NN"))
    else:
        out.append("Not checked: the model was not available. For the record, the best k-NN's side of each target: "
                   f"mAP {percent(knn['mean_ap'])}, AP ll {percent(knn['ap']['ll'])}, AP lr "
                   f"{percent(knn['ap']['lr'])}, top-1 {percent(knn['top1'])}, mean top-2 "
                   f"{percent(mean_top2(best_knn))} over the {len(frequent)} sequences with >= "
                   f"{TOP2_TARGET_MIN_SAMPLES} test samples ({frequent_list}); the map heuristic's mAP "
                   f"{percent(heuristic['mean_ap'])}. "
                   + undecodable_note.format(f"{percent(mean_top2(best_knn, decodable))} for the best k-NN"))

    figures = []
    for m in compared:
        kinds = ["pr_curves", "reliability"] + (["confusion_top1", "confusion_top2"] if m == "model" else [])
        label = "ours" if m == "model" else m
        figures += [(args.work / "eval" / f"{m}-auto" / f"{kind}.png", f"{label}-auto-{kind}.png") for kind in kinds]
    out.append("## Figures (automatic labels)\n")
    out += [f"- [{target}]({target})" for _, target in figures]
    out.append("\nThe evaluations' full outputs (report.md, CSV beside every figure, the SUMO-truth figures) are in "
               f"`{args.work}/eval/<method>-<truth>/`.")
    notes = args.out / "notes.md"  # the reading of the numbers, written by a person after the run
    if notes.exists():
        out.append("\n" + notes.read_text().rstrip("\n"))

    args.out.mkdir(parents=True, exist_ok=True)
    for old in args.out.glob("*-auto-*.png"):  # figures of an earlier run, e.g. of a model no longer there
        old.unlink()
    for source, target in figures:
        shutil.copyfile(source, args.out / target)
    with open(args.out / "metrics.csv.tmp", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["method", "truth", "samples", "mean_ap"] + [f"ap_{c}" for c in CLASSES]
                        + ["top1", "top2", "top3", "mean_ece", "predict_seconds", "eval_seconds"])
        for m in methods:
            for t in TRUTHS:
                x = metrics[(m, t)]
                writer.writerow([m, t, x["samples"], x["mean_ap"]] + [x["ap"][c] for c in CLASSES]
                                + [x["top1"], x["top2"], x["top3"], x["mean_ece"], records[m].get("seconds", ""),
                                   eval_records[(m, t)].get("seconds", "")])
    os.replace(args.out / "metrics.csv.tmp", args.out / "metrics.csv")
    (args.out / "README.md.tmp").write_text("\n".join(out) + "\n")
    os.replace(args.out / "README.md.tmp", args.out / "README.md")


if __name__ == "__main__":
    main()
