# Shared by the study scripts (sourced, not run): the cache checks and run records that make them resumable, and the
# build of the release actseq the numbers come from. The caller sets `actseq` (the binary) and `commit`.

# build_actseq LOG: builds (or checks) the release actseq of this commit, unless ACTSEQ names a binary to use.
build_actseq() {
  [ -z "${ACTSEQ:-}" ] || return 0
  { [ -f build/release/build.ninja ] || cmake --preset release; cmake --build --preset release --target actseq; } \
    > "$1" 2>&1 || { tail -30 "$1" >&2; echo "actseq did not build ($1)" >&2; exit 1; }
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

# epochs_done MODEL: how many epochs the model folder's model.json records (0 when there is none).
epochs_done() {
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('epochs_done', 0))" \
    "$1/model.json" 2>/dev/null || echo 0
}

# train_model MODEL LOG CONFIG SEED EPOCHS EPOCH_SAMPLES [TRAIN OPTIONS...]: one model on $dataset, skipped when
# its model.json has all epochs, continued with --resume when a killed run left its config.json.
train_model() {
  local model=$1 log=$2 config=$3 seed=$4 epochs=$5 epoch_samples=$6 done_epochs
  shift 6
  done_epochs=$(epochs_done "$model")
  if [ "$done_epochs" -ge "$epochs" ]; then echo "== $model: trained ($epochs epochs)"; return; fi
  local resume=()
  [ -f "$model/config.json" ] && resume=(--resume)
  echo "== $model: training ($done_epochs of $epochs epochs done) -> $log"
  run_recorded "$log.run" "$dataset/manifest.json" -- "$actseq" train --data "$dataset" --config "$config" \
    --out "$model" --seed "$seed" --epochs "$epochs" --epoch-samples "$epoch_samples" "$@" "${resume[@]}" \
    >> "$log" 2>&1 || { tail -5 "$log" >&2; exit 1; }
}

# predict_model MODEL PREDS [PREDICT OPTIONS...]: the model's predictions on $dataset's test split, redone only when
# missing or older than the weights or the dataset.
predict_model() {
  local model=$1 preds=$2
  shift 2
  up_to_date "$preds" "$preds.run" "$model/weights.pt" "$dataset/manifest.json" && return
  run_recorded "$preds.run" "$model/weights.pt $dataset/manifest.json" -- "$actseq" predict --model "$model" \
    --data "$dataset" --split test --out "$preds" "$@" > "$preds.log" 2>&1 || { tail -5 "$preds.log" >&2; exit 1; }
}

# score_predictions PREDS OUT [EVAL OPTIONS...]: `actseq eval` of PREDS on $dataset's test split into OUT.
score_predictions() {
  local preds=$1 out=$2
  shift 2
  up_to_date "$out/metrics.json" "$out.run" "$preds" && return
  run_recorded "$out.run" "$preds" -- "$actseq" eval --data "$dataset" --split test --predictions "$preds" "$@" \
    --out "$out" > "$out.log" 2>&1 || { tail -5 "$out.log" >&2; exit 1; }
}

# study_start WORK SCRIPT BOOTSTRAP: the work folder with one writer (a lock held until the script ends), the release
# actseq of this commit, and the globals every study uses: actseq, commit, eval_extra (eval --bootstrap N, none at 0).
study_start() {
  local bootstrap=$3
  mkdir -p "$1/models" "$1/preds" "$1/eval"
  exec 9> "$1/.lock"
  flock -n 9 || { echo "another $2 is running ($1/.lock); wait for it" >&2; exit 1; }
  build_actseq "$1/build.log"
  actseq=${ACTSEQ:-./build/release/apps/actseq}
  [ -x "$actseq" ] || { echo "no actseq binary at $actseq" >&2; exit 2; }
  commit=$(git describe --always --dirty 2>/dev/null || echo unknown)
  eval_extra=()
  [ "$bootstrap" = 0 ] || eval_extra=(--bootstrap "$bootstrap")
}

# json_field FILE KEY: one top-level field of a JSON file ('' when the file or the key is missing).
json_field() {
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get(sys.argv[2], ''))" "$1" "$2" \
    2>/dev/null || true
}
