#!/usr/bin/env bash
# The main job, end to end on generated data (no external data needed): a SUMO town is simulated, its noisy
# recording labeled, the labels measured against SUMO's ground truth, and a small labeled dataset built with its
# Table I. Output in out/demo/ (under a minute on 2 cores after the build). Step 7 adds prediction and replay.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target actseq
actseq=./build/release/apps/actseq
out=out/demo
rm -rf "$out" && mkdir -p "$out"

echo "== 1. simulate scenarios/grid_town.json for 120 s (SUMO through libsumo, 0.3 m recording noise)"
"$actseq" sim run --scenario scenarios/grid_town.json --seed 1 --duration 120 --out "$out/sim"
"$actseq" map info "$out/sim/map.net.xml"
"$actseq" map render "$out/sim/map.net.xml" --out "$out/map.png"

echo "== 2. label every vehicle of the recording (smoothing, HMM lane assignment, actions)"
"$actseq" tracks info "$out/sim/tracks.csv"
"$actseq" label --map "$out/sim/map.net.xml" --tracks "$out/sim/tracks.csv" --agents all \
  --summary "$out/summary.jsonl" --out "$out/labels.csv"
head -n 5 "$out/summary.jsonl"

echo "== 3. the labeler against SUMO's ground truth (5 s windows, noise 0 and 0.3 m)"
"$actseq" sim check-labeler --scenario scenarios/grid_town.json --seeds 1 --duration 120 --noise 0,0.3 \
  --out "$out/check"
sed -n '/## 5 s windows/,/## Whole/p' "$out/check/report.md" | head -n 6

echo "== 4. a small SUMO dataset (train/val/test split by run) and its Table I"
"$actseq" dataset build --sumo --scenario scenarios/intersection4.json --samples 2000 --duration 120 \
  --split 2,1,1 --out "$out/dataset" > "$out/dataset_build.md"
"$actseq" dataset stats "$out/dataset"

echo "== done: $out/map.png, $out/labels.csv, $out/check/report.md (+ confusion_*.png, failures/), $out/dataset/"
