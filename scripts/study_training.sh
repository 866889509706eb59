#!/usr/bin/env bash
# Studies 3-5 of issue #11 on the SUMO dataset, each model trained from scratch with the same budget (EPOCHS x
# EPOCH_SAMPLES weighted draws, seed 1, configs/cpu.json unless the study changes it):
#   3. Table IV ablation: target only; target + social; target + map; all without augmentation; all.
#   4. Table V dataset scale: 5, 10, 50, 100 % of the training split (every 20th / 10th / 2nd sample; the epoch length
#      and the sample weights stay the same, as in the paper).
#   5. An unseen network: trained without one scenario type (its maps leave training and validation), tested on that
#      scenario's test samples beside the model trained on all scenarios (leave-one-scenario-out).
# Every model is scored on the whole test split against the automatic labels (the LOSO models also on their held-out
# scenario only); results/ablation, results/dataset_scale and results/unseen_network get README.md (command, budget,
# wall time and load of every run, tables, the paper's numbers beside ours) and figures.
# Resumable and deterministic: a model folder whose model.json has all epochs is done, a killed training continues
# with --resume (bit-identical weights), predictions and evaluations are redone only when missing or older than the
# model's weights. Needs the dataset of scripts/train_pretrained.sh.
#
#   scripts/study_training.sh [DATASET=out/dataset-step6]      (EPOCHS=5 EPOCH_SAMPLES=16000 ONLY="all scale-5")
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
dataset=${1:-out/dataset-step6}
epochs=${EPOCHS:-5}
epoch_samples=${EPOCH_SAMPLES:-16000}
work=out/study-training
python=/usr/bin/python3
[ -f "$dataset/manifest.json" ] || { echo "no dataset at $dataset: scripts/train_pretrained.sh builds it" >&2; exit 2; }
mkdir -p "$work/models" "$work/configs" "$work/preds" "$work/eval"
exec 9> "$work/.lock"  # two runs at once would train into the same folders
flock -n 9 || { echo "another scripts/study_training.sh is running ($work/.lock); wait for it" >&2; exit 1; }
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
build_actseq "$work/build.log"  # the numbers must come from the code of this commit
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { echo "no actseq binary at $actseq" >&2; exit 2; }
commit=$(git describe --always --dirty 2>/dev/null || echo unknown)

# name | what the config changes (python on dict c) | extra train options
runs=(
  "all||"
  "ablation-target|c['raster']['inputs'].update(social=False, map=False)|"
  "ablation-target-social|c['raster']['inputs'].update(map=False)|"
  "ablation-target-map|c['raster']['inputs'].update(social=False)|"
  "ablation-no-augmentation|c['training'].update(augment=False)|"
  "scale-50||--train-every 2"
  "scale-10||--train-every 10"
  "scale-5||--train-every 20"
  "loso-irregular||--exclude-maps irregular-"
  "loso-intersection4||--exclude-maps intersection4-"
)

for run in "${runs[@]}"; do
  IFS='|' read -r name change options <<< "$run"
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then continue; fi
  config=$work/configs/$name.json
  "$python" - "$config" "$name" "$change" <<'PY'
import json, sys
path, name, change = sys.argv[1:]
c = json.load(open('configs/cpu.json'))
c['name'] = 'cpu-' + name
exec(change)
text = json.dumps(c, indent=2) + '\n'
try:
    if open(path).read() == text: sys.exit(0)  # unchanged: keep its time stamp (the cache depends on it)
except FileNotFoundError:
    pass
open(path + '.tmp', 'w').write(text)
import os; os.replace(path + '.tmp', path)
PY
  model=$work/models/$name
  done_epochs=$("$python" -c "import json,sys; print(json.load(open(sys.argv[1])).get('epochs_done', 0))" \
                "$model/model.json" 2>/dev/null || echo 0)
  if [ "$done_epochs" -lt "$epochs" ]; then
    resume=()
    [ -f "$model/config.json" ] && resume=(--resume)  # a killed run continues (or starts over before epoch 1 ended)
    echo "== $name: training ($done_epochs of $epochs epochs done) -> $model/train.log"
    # shellcheck disable=SC2086  # options are words
    run_recorded "$work/$name.train.run" "$config" -- "$actseq" train --data "$dataset" --config "$config" \
      --out "$model" --seed 1 --epochs "$epochs" --epoch-samples "$epoch_samples" $options "${resume[@]}" \
      >> "$work/$name.train.log" 2>&1 || { tail -5 "$work/$name.train.log" >&2; exit 1; }
  else
    echo "== $name: trained ($epochs epochs)"
  fi
  preds=$work/preds/$name.bin
  if ! up_to_date "$preds" "$work/$name.predict.run" "$model/weights.pt" "$dataset/manifest.json"; then
    echo "== $name: predicting the test split"
    run_recorded "$work/$name.predict.run" "$model/weights.pt $dataset/manifest.json" -- \
      "$actseq" predict --model "$model" --data "$dataset" --split test --no-calibration --out "$preds" \
      > "$work/$name.predict.log" 2>&1  # the paper's tables: the plain softmax, as the paper's network has
  fi
  scopes=(all)
  case $name in all|loso-*) scopes+=(irregular- intersection4-) ;; esac
  for scope in "${scopes[@]}"; do
    scored=$work/eval/$name-${scope%-}
    maps=()
    [ "$scope" = all ] || maps=(--maps "$scope")
    up_to_date "$scored/metrics.json" "$scored.run" "$preds" && continue
    run_recorded "$scored.run" "$preds" -- "$actseq" eval --data "$dataset" --split test --predictions "$preds" \
      "${maps[@]}" --out "$scored" > "$scored.log" 2>&1
  done
done

"$python" scripts/study_training_report.py --work "$work" --dataset "$dataset" --epochs "$epochs" \
  --epoch-samples "$epoch_samples" --commit "$commit" --load "$(uptime)" \
  --command "EPOCHS=$epochs EPOCH_SAMPLES=$epoch_samples scripts/study_training.sh $dataset"
