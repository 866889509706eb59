#!/usr/bin/env bash
# The quality half of the step-7 spike: each candidate trained for the same number of samples (3 epochs of 20,000,
# drawn by the paper's weighted sampling, seed 1) on a SUMO dataset, then its validation mAP on 4,000 val samples.
# Resumable: a candidate whose model folder has its 3 epochs is skipped, a killed one continues (--resume).
#
#   scripts/spike_predictor_quality.sh DATASET [OUT=out/spike-quality] [CANDIDATES...]
set -euo pipefail
cd "$(dirname "$0")/.."
dataset=${1:?usage: spike_predictor_quality.sh DATASET [OUT] [CANDIDATES...]}
out=${2:-out/spike-quality}
shift $(( $# >= 2 ? 2 : 1 ))
candidates=("$@")
[ ${#candidates[@]} -gt 0 ] || candidates=(r64-s4-w8 r64-s4-w16 r64-s2-w8)
actseq=./build/release/apps/actseq
mkdir -p "$out/configs"
./build/release/bench/spike_predictor --write-configs "$out/configs"
for name in "${candidates[@]}"; do
  model="$out/$name"
  if [ -f "$model/log.csv" ] && [ "$(($(wc -l < "$model/log.csv") - 1))" -ge 3 ]; then
    echo "== $name: done"; continue
  fi
  resume=()
  [ -f "$model/checkpoint.pt" ] && resume=(--resume)
  echo "== $name: training ($(date -u +%H:%M:%S))"
  "$actseq" train --data "$dataset" --config "$out/configs/$name.json" --out "$model" --seed 1 "${resume[@]}" \
    > "$out/$name.log" 2> "$out/$name.progress"
  tail -n 1 "$model/log.csv"
done
echo "| candidate | val mAP after 60,000 samples | AP c | tl | tr | ll | lr | samples/s (this run) |"
echo "|:--|--:|--:|--:|--:|--:|--:|--:|"
for name in "${candidates[@]}"; do
  IFS=, read -r epoch lr loss vloss map c tl tr ll lrr rate wait secs < <(tail -n 1 "$out/$name/log.csv")
  printf '| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.0f |\n' "$name" "$map" "$c" "$tl" "$tr" "$ll" "$lrr" "$rate"
done
