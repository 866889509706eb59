#!/usr/bin/env bash
# Every study of issue #11 on the SUMO dataset, from scratch or resumed after a kill (each part keeps its own cache;
# see the scripts): the dataset and the pretrained model when missing (scripts/train_pretrained.sh), Tables II/III
# (scripts/study_prediction.sh -> results/prediction), rasters of the model's failures (results/prediction/failures),
# and Tables IV/V and the unseen-network study (scripts/study_training.sh -> results/ablation, results/dataset_scale,
# results/unseen_network). About 2.5 h on the 2-core VM with nothing cached (the pretrained model: 47 min of it).
#
#   scripts/studies.sh [DATASET=out/dataset-step6]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
dataset=${1:-out/dataset-step6}
mkdir -p out
{ [ -f build/release/build.ninja ] || cmake --preset release; cmake --build --preset release --target actseq; } \
  > out/studies-build.log 2>&1 || { tail -30 out/studies-build.log >&2; echo "actseq did not build" >&2; exit 1; }
actseq=${ACTSEQ:-./build/release/apps/actseq}
export ACTSEQ=$actseq  # built once here

if [ ! -f "$dataset/manifest.json" ] || [ ! -f results/models/cpu/weights.pt ]; then
  echo "== dataset and pretrained model (scripts/train_pretrained.sh)"
  scripts/train_pretrained.sh "$dataset"
fi
echo "== studies 1-2: Tables II and III"
scripts/study_prediction.sh "$dataset" results/models/cpu results/prediction
echo "== where the model fails"
failures_eval=out/study-prediction/eval/model-auto
/usr/bin/python3 scripts/study_failures.py --eval "$failures_eval" --data "$dataset" --actseq "$actseq" \
  --out results/prediction/failures
echo "== studies 3-5: ablation, dataset scale, unseen network"
scripts/study_training.sh "$dataset"
