#!/usr/bin/env bash
# The pretrained CPU-default model of results/models/cpu (issue #10): the step-4 SUMO dataset built with the step-6
# labeler, configs/cpu.json trained on it for 12 epochs of 40,000 samples, seed 1, and the files a user needs copied
# into results/models/cpu (config, weights, calibration, log, curves, model.json, the dataset's Table I).
# Resumable: an existing dataset is reused, a killed training continues with --resume.
#
#   scripts/train_pretrained.sh [DATASET=out/dataset-step6] [MODEL=out/models/cpu]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
dataset=${1:-out/dataset-step6}
model=${2:-out/models/cpu}
actseq=./build/release/apps/actseq
if [ ! -f "$dataset/manifest.json" ]; then
  "$actseq" dataset build --sumo \
    --scenario scenarios/grid_town.json scenarios/arterial.json scenarios/irregular.json scenarios/intersection4.json \
    --samples 200000 --split 10,1,1 --jobs 2 --threads 2 --out "$dataset"
fi
resume=()
[ -f "$model/checkpoint.pt" ] && resume=(--resume)
"$actseq" train --data "$dataset" --config configs/cpu.json --out "$model" --seed 1 --epochs 12 "${resume[@]}"
mkdir -p results/models/cpu
cp "$model"/{config.json,weights.pt,calibration.json,log.csv,curves.png,model.json} results/models/cpu/
"$actseq" dataset stats "$dataset" > results/models/cpu/table1.md
echo "results/models/cpu: $(du -sh results/models/cpu | cut -f1)"
