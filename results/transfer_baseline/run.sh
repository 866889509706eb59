#!/usr/bin/env bash
# The pretrained model (trained on the four named scenarios) on held-out generated layouts vs in distribution.
set -euo pipefail
A=${ACTSEQ:-build/release/apps/actseq}
W=out/transfer-baseline
mkdir -p $W
export OMP_WAIT_POLICY=PASSIVE
for ds in dataset-s9:out/dataset-s9 generated:${GENERATED:-out/dataset-generated}; do
  name=${ds%%:*}; path=${ds#*:}
  $A eval --data $path --split test --model results/models/cpu --bootstrap 1000 --sequence-actions 3 --threads 2 --out $W/$name-model > $W/$name-model.log 2>&1
  $A eval --data $path --split test --model results/models/cpu --no-calibration --bootstrap 1000 --threads 2 --out $W/$name-model-uncal > $W/$name-model-uncal.log 2>&1
  $A eval --data $path --split test --baseline map --bootstrap 1000 --sequence-actions 3 --out $W/$name-map > $W/$name-map.log 2>&1
done
