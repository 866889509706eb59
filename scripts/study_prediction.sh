#!/usr/bin/env bash
# Studies 1 and 2 of issue #11 (the paper's Tables II and III) on the SUMO dataset's test split: random, k-NN 9/50/100,
# the map heuristic and, when MODEL_DIR/weights.pt exists, the trained network; each scored against the automatic
# labels and against SUMO truth. OUT_DIR gets README.md (command, commit, load, wall times, Table I, Table II per
# truth with the auto -> SUMO loss, Table III ours vs the best k-NN, the issue's targets MET / MISSED), metrics.csv
# and the figures worth looking at.
# Resumable: predictions are cached in out/study-prediction/<method>.bin and evaluations in
# out/study-prediction/eval/<method>-<truth>/, each redone only when missing, older than its inputs (the dataset's
# manifest, the actseq binary, the model's weights and config) or made from other inputs. The release actseq is built
# first (a no-op when it is up to date) unless ACTSEQ names a binary to use.
#
#   scripts/study_prediction.sh [DATASET=out/dataset-step6] [MODEL_DIR=results/models/cpu] [OUT_DIR=results/prediction]
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
dataset=${1:-out/dataset-step6}
model=${2:-results/models/cpu}
dest=${3:-results/prediction}
work=out/study-prediction
python=/usr/bin/python3
[ -f "$dataset/manifest.json" ] || { echo "no dataset at $dataset: scripts/train_pretrained.sh builds it" >&2; exit 2; }
mkdir -p "$work/eval"
exec 9> "$work/.lock"  # two runs at once would mix each other's cached predictions and records
flock -n 9 || { echo "another scripts/study_prediction.sh is running ($work/.lock); wait for it" >&2; exit 1; }
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
build_actseq "$work/build.log"  # the numbers must come from the code of this commit
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { echo "no actseq binary at $actseq" >&2; exit 2; }
commit=$(git describe --always --dirty 2>/dev/null || echo unknown)

methods=(random knn-9 knn-50 knn-100 map)
[ -f "$model/weights.pt" ] && methods+=(model)

# Sets `command` to the command that writes method $1's test predictions to $2.
set_prediction_command() {
  case $1 in
    random) command=("$actseq" baseline --baseline random --train "$dataset" --data "$dataset" --split test
                     --out "$2") ;;
    knn-*) command=("$actseq" baseline --baseline knn --k "${1#knn-}" --train "$dataset" --data "$dataset" --split test
                    --out "$2") ;;
    map) command=("$actseq" baseline --baseline map --data "$dataset" --split test --out "$2") ;;
    # the paper's network has no calibration: its tables are of the plain softmax (issue #20 part 4 adds one)
    model) command=("$actseq" predict --model "$model" --data "$dataset" --split test --no-calibration --out "$2") ;;
  esac
}
prediction_inputs() {
  printf '%s\n' "$dataset/manifest.json" "$actseq"
  [ "$1" != model ] || printf '%s\n' "$model/weights.pt" "$model/config.json"
  # predict runs in actseq-torch beside the light actseq
  [ "$1" != model ] || [ ! -x "$(dirname "$actseq")/actseq-torch" ] || echo "$(dirname "$actseq")/actseq-torch"
}

for method in "${methods[@]}"; do
  preds=$work/$method.bin
  mapfile -t inputs < <(prediction_inputs "$method")
  if up_to_date "$preds" "$work/$method.run" "${inputs[@]}"; then
    echo "== $method: predictions up to date ($preds)"
  else
    echo "== $method: predicting"
    rm -f "$preds" "$work/$method.run"
    set_prediction_command "$method" "$preds"  # predictions files are written atomically: never half a file
    run_recorded "$work/$method.run" "${inputs[*]}" -- "${command[@]}"
  fi
  for truth in auto sumo; do
    scored=$work/eval/$method-$truth
    if up_to_date "$scored/metrics.json" "$scored.run" "$preds" "$actseq"; then continue; fi
    run_recorded "$scored.run" "$preds $actseq" -- \
      "$actseq" eval --data "$dataset" --split test --predictions "$preds" --truth "$truth" --out "$scored"
  done
done

# Table I, without the line that names the files stats wrote into the dataset folder.
"$actseq" dataset stats "$dataset" | grep -v '^wrote ' > "$work/table1.md"

mkdir -p "$dest"
"$python" scripts/study_prediction_report.py --work "$work" --dataset "$dataset" --model "$model" --out "$dest" \
  --command "scripts/study_prediction.sh $dataset $model $dest" --commit "$commit" --load "$(uptime)" \
  --methods "${methods[@]}"
echo "wrote $dest/README.md, $dest/metrics.csv and figures"
