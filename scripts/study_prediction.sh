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
if [ -z "${ACTSEQ:-}" ]; then  # the numbers must come from the code of this commit: build (or check) actseq
  build_log=$work/build.log
  { [ -f build/release/build.ninja ] || cmake --preset release; cmake --build --preset release --target actseq; } \
    > "$build_log" 2>&1 || { tail -30 "$build_log" >&2; echo "actseq did not build ($build_log)" >&2; exit 1; }
fi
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
    model) command=("$actseq" predict --model "$model" --data "$dataset" --split test --out "$2") ;;
  esac
}
prediction_inputs() {
  printf '%s\n' "$dataset/manifest.json" "$actseq"
  [ "$1" != model ] || printf '%s\n' "$model/weights.pt" "$model/config.json"
  # predict runs in actseq-torch beside the light actseq
  [ "$1" != model ] || [ ! -x "$(dirname "$actseq")/actseq-torch" ] || echo "$(dirname "$actseq")/actseq-torch"
}

# up_to_date OUTPUT RECORD INPUTS...: OUTPUT exists, is newer than every input and RECORD says it came from them.
up_to_date() {
  local output=$1 record=$2; shift 2
  [ -f "$output" ] && [ -f "$record" ] || return 1
  [ "$(sed -n 's/^inputs=//p' "$record")" = "$*" ] || return 1
  local input
  for input; do [ "$output" -nt "$input" ] || return 1; done
}

# run_recorded RECORD INPUTS -- COMMAND...: runs COMMAND and writes RECORD (inputs, command, seconds, load at the
# start, commit, when actseq was built, finish time) as key=value lines for the report.
run_recorded() {
  local record=$1 inputs=$2; shift 3
  local load start end
  load=$(uptime | sed 's/.*load average: //')
  start=$(date +%s.%N)
  "$@"
  end=$(date +%s.%N)
  {
    echo "inputs=$inputs"
    echo "command=$*"
    echo "seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')"
    echo "load=$load"
    echo "commit=$commit"
    echo "binary_built=$(date -u -r "$actseq" '+%Y-%m-%d %H:%M UTC')"
    echo "finished=$(date -u '+%Y-%m-%d %H:%M UTC')"
  } > "$record.tmp"
  mv "$record.tmp" "$record"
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
