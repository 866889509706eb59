#!/usr/bin/env bash
# The main job, end to end on generated data (no external data needed): a SUMO town is simulated, its noisy
# recording labeled, the labels measured against SUMO's ground truth, and a small labeled dataset built with its
# Table I, then the pretrained network predicts its test split and is scored against k-NN and the map heuristic.
# Output in out/demo/ (about a minute on 2 cores after the build). Step 9 adds replay.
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
# Seeds from 1001: runs the pretrained model never saw (its dataset: 96 runs, seeds 1 .. 24 per scenario).
"$actseq" dataset build --sumo --scenario scenarios/intersection4.json --samples 2000 --duration 120 \
  --split 2,1,1 --seed 1001 --out "$out/dataset" > "$out/dataset_build.md"
"$actseq" dataset stats "$out/dataset"

echo "== 5. the pretrained network (results/models/cpu) against k-NN (k = 50) and the map heuristic on its test split"
"$actseq" raster --data "$out/dataset" --split test --sample 0 --out "$out/raster_test0.png"
"$actseq" predict --model results/models/cpu --data "$out/dataset" --split test --out "$out/preds_model.bin"
"$actseq" eval --data "$out/dataset" --split test --predictions "$out/preds_model.bin" --out "$out/eval_model"
"$actseq" eval --data "$out/dataset" --split test --baseline knn --k 50 --train "$out/dataset" --out "$out/eval_knn"
"$actseq" eval --data "$out/dataset" --split test --baseline map --out "$out/eval_map"

echo "== done: $out/map.png, $out/labels.csv, $out/check/report.md (+ confusion_*.png, failures/), $out/dataset/,"
echo "   $out/raster_test0.png (what the network sees), $out/eval_{model,knn,map}/report.md"
