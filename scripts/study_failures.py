#!/usr/bin/python3
"""Where the model fails (issue #11): picks test samples whose top-1 ordered sequence is wrong, for the sequences
the model misses most, renders what the network saw (`actseq raster`) and writes OUT/README.md with the truth and
the top-3 of each. Reads the samples.csv of an `actseq eval` folder. Deterministic: the first failures by position.
"""
import argparse
import csv
import os
import subprocess
from collections import Counter, defaultdict
from pathlib import Path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--eval", required=True, type=Path, help="actseq eval folder with samples.csv")
    parser.add_argument("--data", required=True, help="the dataset it scored")
    parser.add_argument("--actseq", required=True)
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--sequences", type=int, default=5, help="how many of the most missed sequences")
    parser.add_argument("--per-sequence", type=int, default=2)
    parser.add_argument("--min-count", type=int, default=50, help="sequences with at least this many test samples")
    parser.add_argument("--resolution", default="64", help="raster side in pixels: the model's (configs/cpu.json: 64)")
    args = parser.parse_args()

    with (args.eval / "samples.csv").open() as f:
        rows = list(csv.DictReader(f))
    counts = Counter(r["truth"] for r in rows)
    misses = defaultdict(list)
    for r in rows:
        if r["hit_rank"] != "1":
            misses[r["truth"]].append(r)
    # The decodable sequences (at most two actions) with the highest top-1 miss share among the frequent ones, then
    # the most frequent longer truth, which no decoder of two actions can hit (shown once).
    frequent = [s for s, n in counts.items() if n >= args.min_count and misses[s]]
    decodable = [s for s in frequent if s.count(",") <= 1]
    worst = sorted(decodable, key=lambda s: (-len(misses[s]) / counts[s], -counts[s], s))[: args.sequences]
    worst += sorted((s for s in frequent if s.count(",") > 1), key=lambda s: (-counts[s], s))[:1]
    args.out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Where the model fails: rasters of test samples whose top-1 sequence is wrong\n",
        f"From `{args.eval}/samples.csv` ({len(rows):,} test samples): the {args.sequences} sequences of at most two "
        f"actions with >= {args.min_count} samples and the highest top-1 miss share, and the most frequent longer "
        f"truth (always a miss: the decoder proposes at most two actions); {args.per_sequence} misses of each, spread "
        f"over the split. Each PNG is the network's input at its {args.resolution} px (`actseq raster`: 5 frames x 7 "
        "layers, the target at the centre, heading up).\n",
        "| truth | samples | top-1 misses | sample | top-1 | top-2 | top-3 | raster |",
        "| :--- | ---: | ---: | :--- | :--- | :--- | :--- | :--- |",
    ]
    for sequence in worst:
        chosen = misses[sequence]  # spread over the split (runs, scenarios), not the first run's neighbours
        for r in [chosen[i * len(chosen) // args.per_sequence] for i in range(min(args.per_sequence, len(chosen)))]:
            name = f"{sequence.replace(',', '-')}_{r['position']}.png"
            subprocess.run([args.actseq, "raster", "--data", args.data, "--split", "test", "--sample", r["position"],
                            "--resolution", args.resolution, "--out", str(args.out / name)], check=True, stdout=subprocess.DEVNULL)
            share = f"{100 * len(misses[sequence]) / counts[sequence]:.0f} %"
            lines.append(f"| {sequence} | {counts[sequence]} | {share} | `{r['sample_id']}` | {r['top1']} | "
                         f"{r['top2']} | {r['top3']} | [{name}]({name}) |")
    text = "\n".join(lines) + "\n"
    notes = args.out / "notes.md"
    if notes.exists():
        text += "\n" + notes.read_text()
    (args.out / "README.md.tmp").write_text(text)
    os.replace(args.out / "README.md.tmp", args.out / "README.md")
    print(f"wrote {args.out}/README.md and {sum(1 for _ in args.out.glob('*.png'))} rasters")


if __name__ == "__main__":
    main()
