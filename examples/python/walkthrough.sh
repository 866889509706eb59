#!/usr/bin/env bash
# The walk-through of examples/python/README.md, every step in order: a SUMO dataset built by actseq, a PyTorch model
# trained on it in Python (train.py: actseq.Dataset in a DataLoader) and exported as a TorchScript model folder, that
# folder scored by `actseq eval --model` and in Python (score.py, the same numbers), and run in the loop by
# `actseq replay --model`. A few minutes on 2 cores; --tiny is the seconds-long version the tests run
# (tests/python/test_example.py).
#
#   examples/python/walkthrough.sh [--tiny] [OUT]        (OUT: default out/example, replaced)
#
# ACTSEQ (default build/release/apps/actseq) and PYTHONPATH (default build/release/python) find the build.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
sizes=full
if [ "${1:-}" = "--tiny" ]; then
  sizes=tiny
  shift
fi
out=${1:-out/example}
actseq=${ACTSEQ:-$source_dir/build/release/apps/actseq}
python=${PYTHON:-/usr/bin/python3}
export PYTHONPATH=${PYTHONPATH:-$source_dir/build/release/python}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # LibTorch's OpenMP threads must not spin on a shared machine
scenario=$source_dir/scenarios/intersection4.json

if [ "$sizes" = tiny ]; then  # about 2 x 60 simulated seconds for training, one run each for val and test
  build_sizes=(--samples 100 --duration 60 --split "2,1,1")
  train_sizes=(--epochs 1 --epoch-samples 256)
  replay_sizes=(--duration 20 --ego none --no-video)
else
  build_sizes=(--samples 2000 --duration 120 --split "4,1,1")
  train_sizes=(--epochs 5 --epoch-samples 2000)
  replay_sizes=(--duration 60 --ego auto)
fi
rm -rf "$out" && mkdir -p "$out"

echo "== 1. a small SUMO dataset: scenarios/intersection4.json simulated, recorded with noise, labeled, split by run"
"$actseq" dataset build --sumo --scenario "$scenario" "${build_sizes[@]}" --quiet --out "$out/dataset" \
  > "$out/dataset_build.md"
"$actseq" dataset stats "$out/dataset" | sed -n '/^| Split/,/^$/p'

echo "== 2. train a PyTorch model in Python on actseq.Dataset, export it as a TorchScript model folder"
"$python" "$here/train.py" --data "$out/dataset" --out "$out/model" "${train_sizes[@]}"

echo "== 3. score it: actseq eval --model, and the same in Python (actseq.Dataset + actseq.evaluate)"
"$actseq" eval --data "$out/dataset" --model "$out/model" --threads 2 --out "$out/eval"
"$python" "$here/score.py" --data "$out/dataset" --model "$out/model" --predictions "$out/python-test.bin"
"$actseq" eval --data "$out/dataset" --predictions "$out/python-test.bin" --out "$out/eval-python"

echo "== 4. run it in the loop: actseq replay --model predicts online inside a running SUMO simulation"
"$actseq" replay --scenario "$scenario" --model "$out/model" "${replay_sizes[@]}" --threads 2 --quiet \
  --out "$out/replay"
sed -n '/^## Counts/,/^| labeler, 0-3 s/p' "$out/replay/report.md"
echo "walkthrough: done; everything is in $out (eval/metrics.json, replay/metrics.json, replay/predictions.csv)"
