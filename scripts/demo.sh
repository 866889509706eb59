#!/usr/bin/env bash
# The main job, end to end on generated data (no external data needed): a SUMO town is simulated, its noisy
# recording labeled, the labels measured against SUMO's ground truth, and a small labeled dataset built with its
# Table I, the pretrained network predicts its test split and is scored against k-NN and the map heuristic, and a
# closed-loop replay predicts online inside a running SUMO simulation, is scored against what then happens and is
# rendered as a video. Everything lands in out/demo/, summed up with its figures in out/demo/report.md (a few
# minutes on 2 cores after the build; each step's wall time is in the report).
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target actseq
actseq=./build/release/apps/actseq
out=out/demo
rm -rf "$out" && mkdir -p "$out"
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
demo_start=$(date +%s.%N)
step_title=""
# step TITLE: prints the step and records the wall time of the previous one in out/demo/steps.tsv (for the report).
step() {
  local now
  now=$(date +%s.%N)
  [ -z "$step_title" ] || printf '%s\t%s\n' "$step_title" "$(awk -v a="$step_start" -v b="$now" 'BEGIN { printf "%.1f", b - a }')" \
    >> "$out/steps.tsv"
  step_title=$1
  step_start=$now
  [ -z "$1" ] || echo "== $1"
}

step "1. simulate scenarios/grid_town.json for 120 s (SUMO through libsumo, 0.3 m recording noise)"
"$actseq" sim run --scenario scenarios/grid_town.json --seed 1 --duration 120 --out "$out/sim"
"$actseq" map info "$out/sim/map.net.xml"
"$actseq" map render "$out/sim/map.net.xml" --out "$out/map.png"

step "2. label every vehicle of the recording (smoothing, HMM lane assignment, actions)"
"$actseq" tracks info "$out/sim/tracks.csv"
"$actseq" label --map "$out/sim/map.net.xml" --tracks "$out/sim/tracks.csv" --agents all \
  --summary "$out/summary.jsonl" --out "$out/labels.csv"
head -n 5 "$out/summary.jsonl"

step "3. the labeler against SUMO's ground truth (5 s windows, noise 0 and 0.3 m)"
"$actseq" sim check-labeler --scenario scenarios/grid_town.json --seeds 1 --duration 120 --noise 0,0.3 \
  --out "$out/check"
sed -n '/## 5 s windows/,/## Whole/p' "$out/check/report.md" | head -n 6

step "4. a small SUMO dataset (train/val/test split by run) and its Table I"
# Seeds from 1001: runs the pretrained model never saw (its dataset: 96 runs, seeds 1 .. 24 per scenario).
"$actseq" dataset build --sumo --scenario scenarios/intersection4.json --samples 2000 --duration 120 \
  --split 2,1,1 --seed 1001 --out "$out/dataset" > "$out/dataset_build.md"
"$actseq" dataset stats "$out/dataset" | grep -v '^wrote ' | tee "$out/table1.md"

step "5. the pretrained network (results/models/cpu) against k-NN (k = 50) and the map heuristic on its test split"
"$actseq" raster --data "$out/dataset" --split test --sample 0 --out "$out/raster_test0.png"
"$actseq" predict --model results/models/cpu --data "$out/dataset" --split test --out "$out/preds_model.bin"
"$actseq" eval --data "$out/dataset" --split test --predictions "$out/preds_model.bin" --out "$out/eval_model"
"$actseq" eval --data "$out/dataset" --split test --baseline knn --k 50 --train "$out/dataset" --out "$out/eval_knn"
"$actseq" eval --data "$out/dataset" --split test --baseline map --out "$out/eval_map"

step "6. closed-loop replay: the pretrained network predicts online inside a running SUMO simulation (seed 1001)"
"$actseq" replay --scenario scenarios/grid_town.json --model results/models/cpu --ego auto --duration 120 --seed 1001 \
  --out "$out/replay"
sed -n '/^## Speed/,/^## Counts/p' "$out/replay/report.md" | sed -n 3p

step ""  # the last step's wall time
echo "== 7. the report"
/usr/bin/python3 scripts/demo_report.py --demo "$out" --seconds "$(awk -v a="$demo_start" -v b="$(date +%s.%N)" \
  'BEGIN { printf "%.0f", b - a }')" --commit "$(git describe --always --dirty 2>/dev/null || echo unknown)"
echo "== done: $out/report.md (figures beside it), $out/replay/video.mp4, $out/dataset/, $out/eval_{model,knn,map}/"
