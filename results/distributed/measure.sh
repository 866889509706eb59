#!/usr/bin/env bash
# Data-parallel training throughput on one machine (results/distributed/README.md): configs/cpu.json, one short
# epoch, as 1 process x 1 thread, 1 process x 2 threads and 2 processes x 1 thread (Gloo over loopback TCP).
# Usage: results/distributed/measure.sh BUILD_DIR DATASET OUT_DIR [EPOCH_SAMPLES]. Resumable: a finished run is kept.
set -euo pipefail
build=$1 dataset=$2 out=$3 samples=${4:-384}
actseq="$build/apps/actseq"
export OMP_WAIT_POLICY=PASSIVE
mkdir -p "$out"
# cpu.json with a 64-sample validation: the training part, which the samples/s measure, is cpu.json's.
/usr/bin/python3 - "$out/cpu-short.json" <<'PY'
import json, sys
config = json.load(open("configs/cpu.json"))
config["training"]["validation_samples"] = 64
json.dump(config, open(sys.argv[1], "w"), indent=1)
PY
common=(train --data "$dataset" --config "$out/cpu-short.json" --epochs 1 --epoch-samples "$samples" --seed 1)
run() {  # name, then the command's processes as "threads:rank" items
  local name=$1; shift
  [[ -f "$out/$name/log.csv" ]] && return 0
  rm -rf "$out/$name"
  if [[ $# -eq 1 ]]; then
    "$actseq" "${common[@]}" --out "$out/$name" --threads "$1" > "$out/$name.log" 2>&1
  else
    local pids=()
    for rank in 0 1; do
      "$actseq" "${common[@]}" --out "$out/$name" --threads 1 --world-size 2 --rank "$rank" \
        --master-addr 127.0.0.1 --master-port 29651 > "$out/$name.rank$rank.log" 2>&1 &
      pids+=($!)
    done
    for pid in "${pids[@]}"; do wait "$pid"; done
  fi
}
uptime > "$out/uptime-before.txt"
run one-x1 1
run one-x2 2
run two-x1 1 1
uptime > "$out/uptime-after.txt"
for name in one-x1 one-x2 two-x1; do
  echo "$name $(tail -n 1 "$out/$name/log.csv" | cut -d, -f11,12)"
done
