#!/usr/bin/env bash
# Issue #21's predictor arms on one 120 s replay of scenarios/closed_loop_merge.json each (seed 101, ego f0.3 under
# the prediction policy): the network (results/models/cpu, calibrated), the map heuristic, k-NN (k = 9, fitted on a
# dataset folder's train split) and always cruise; then summary.md / summary.json from their files.
# Usage: results/closed_loop/arms/run.sh BUILD_DIR KNN_DATASET OUT_DIR
set -euo pipefail
build=${1:?build dir}
knn_data=${2:?dataset folder for k-NN}
out=${3:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
actseq="$build/apps/actseq"
export OMP_WAIT_POLICY=PASSIVE SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
common=(--scenario scenarios/closed_loop_merge.json --ego f0.3 --seed 101 --duration 120 --no-video --quiet
        --threads 1 --ego-policy prediction)
declare -A arm_options=(
  [network]="--model results/models/cpu"
  [map-heuristic]="--predictor map-heuristic"
  [knn]="--predictor knn --knn-data $knn_data --knn-k 9"
  [cruise]="--predictor cruise")
for arm in network map-heuristic knn cruise; do
  if [[ -f "$out/$arm/metrics.json" ]]; then echo "$arm: done before"; continue; fi
  start=$(date +%s)
  # shellcheck disable=SC2086  # the arm's options are words
  "$actseq" replay "${common[@]}" ${arm_options[$arm]} --out "$out/$arm"
  echo "$arm: $(( $(date +%s) - start )) s wall, load $(cut -d' ' -f1-3 /proc/loadavg)"
done
/usr/bin/python3 "$here/summarise.py" "$out" "$here"
