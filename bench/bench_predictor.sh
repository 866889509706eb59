#!/usr/bin/env bash
# Training and whole-scene inference speed of the predictor (results/bench_predictor.md, issue #10 section 4).
#   bench/bench_predictor.sh [DATASET=out/dataset-step6] [MODEL=results/models/cpu]
# Training: one epoch of each configuration through `actseq train` (loader, augmentation, Adam), validation cut to
# 64 samples so the epoch is the training; samples/s and the data-wait share come from the run's log.csv.
# Inference: bench_predictor_scene, the 50 vehicles of one moment of the test split, rasters + one forward pass.
set -euo pipefail
cd "$(dirname "$0")/.."
dataset=${1:-out/dataset-step6}
model=${2:-results/models/cpu}
actseq=./build/release/apps/actseq
work=$(mktemp -d /tmp/bench_predictor.XXXXXX)
trap 'rm -rf "$work"' EXIT
uptime
train_speed() {  # name config epoch_samples
  /usr/bin/python3 - "$2" "$work/$1.json" <<'PY'
import json, sys
config = json.load(open(sys.argv[1]))
config["training"]["validation_samples"] = 64
json.dump(config, open(sys.argv[2], "w"))
PY
  "$actseq" train --data "$dataset" --config "$work/$1.json" --out "$work/$1" --epochs 1 --epoch-samples "$3" \
    --threads 2 > /dev/null 2>&1
  IFS=, read -r _ _ loss _ _ _ _ _ _ _ rate wait secs < <(tail -n 1 "$work/$1/log.csv")
  printf '| %s | %s | %.0f | %.2f %% |\n' "$1" "$3" "$rate" "$(awk -v w="$wait" 'BEGIN { print 100 * w }')"
}
echo "| configuration | samples in the epoch | training samples/s | data-wait share |"
echo "|:--|--:|--:|--:|"
train_speed cpu configs/cpu.json 12800
train_speed paper configs/paper.json 64
echo
./build/release/bench/bench_predictor_scene --data "$dataset" --model "$model" --split test --threads 2 --repeats 30
uptime
