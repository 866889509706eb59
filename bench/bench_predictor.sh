#!/usr/bin/env bash
# CPU speed of the predictor end to end (results/bench_predictor.md; issue #20 part 1), one table:
#   bench/bench_predictor.sh [--before DIR] [--after DIR] [--data DATASET] [--model MODEL] [--train-samples N]
# DIR is a build folder (DIR/apps/actseq, DIR/bench/bench_predictor_scene); --after defaults to build/release,
# --before (e.g. a build of an older commit) is optional and adds its column and the after/before ratio.
#   training:  one epoch of configs/cpu.json through `actseq train` (loader, augmentation, Adam; validation cut to
#              64 samples), samples/s from the run's log.csv
#   predict:   `actseq predict` of the whole test split, samples / wall time of the command (model load included)
#   scene:     bench_predictor_scene, 50 vehicles of one moment: rasters + one forward, median ms of 30 runs
# Each figure has the 1-minute load average (uptime) read just before it. The before and after runs of training
# and predict must give the same bytes (weights.pt, the predictions file): the script says whether they do.
# Runtime on the 2-core VM: about 1.5 min per build folder (dataset-s9: 17,685 test samples; 12,800 train).
set -euo pipefail
cd "$(dirname "$0")/.."
before=""
after=build/release
dataset=out/dataset-s9
model=results/models/cpu
train_samples=12800
while [[ $# -gt 0 ]]; do
  case $1 in
    --before) before=$2; shift 2 ;;
    --after) after=$2; shift 2 ;;
    --data) dataset=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --train-samples) train_samples=$2; shift 2 ;;
    *) echo "bench_predictor.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # the project's rule for LibTorch runs on a shared machine
work=$(mktemp -d /tmp/bench_predictor.XXXXXX)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - configs/cpu.json "$work/cpu.json" <<'PY'
import json, sys
config = json.load(open(sys.argv[1]))
config["training"]["validation_samples"] = 64
json.dump(config, open(sys.argv[2], "w"))
PY
load() { cut -d' ' -f1 /proc/loadavg; }
now() { date +%s.%N; }

# measure NAME DIR: fills the results of one build folder into $work/NAME.* files.
measure() {
  local name=$1 dir=$2
  load > "$work/$name.train_load"
  "$dir/apps/actseq" train --data "$dataset" --config "$work/cpu.json" --out "$work/$name-model" --epochs 1 \
    --epoch-samples "$train_samples" --threads 2 > /dev/null 2> "$work/$name.train_err" ||
    { cat "$work/$name.train_err" >&2; exit 1; }
  tail -n 1 "$work/$name-model/log.csv" | cut -d, -f11 > "$work/$name.train"
  load > "$work/$name.predict_load"
  local start end plain=()
  # A binary that applies calibration.json predicts without it here, so its bytes compare with an older binary's.
  if "$dir/apps/actseq" predict --help 2>/dev/null | grep -q -- --no-calibration; then plain=(--no-calibration); fi
  start=$(now)
  "$dir/apps/actseq" predict --model "$model" --data "$dataset" --split test --out "$work/$name.preds.bin" \
    --threads 2 "${plain[@]}" > /dev/null 2> "$work/$name.predict_err" ||
    { cat "$work/$name.predict_err" >&2; exit 1; }
  end=$(now)
  awk -v s="$start" -v e="$end" -v n="$count" 'BEGIN { printf "%.0f\n", n / (e - s) }' > "$work/$name.predict"
  load > "$work/$name.scene_load"
  "$dir/bench/bench_predictor_scene" --data "$dataset" --model "$model" --split test --threads 2 --repeats 30 \
    > "$work/$name.scene_out"
  grep -F '**whole scene**' "$work/$name.scene_out" | awk -F'|' '{ gsub(/[* ]/, "", $3); print $3 }' \
    > "$work/$name.scene"
  grep -F 'network forward' "$work/$name.scene_out" | awk -F'|' '{ gsub(/ /, "", $3); print $3 }' \
    > "$work/$name.forward"
}

count=$(/usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); \
print(next(s['samples'] for s in m['splits'] if s['name'] == 'test'))" "$dataset/manifest.json")
echo "bench_predictor: $(date -u +%FT%TZ), commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo '+changes'), $(nproc) cores, dataset $dataset ($count test samples), model $model"
echo "uptime at start: $(uptime)"
[[ -n $before ]] && measure before "$before"
measure after "$after"
echo "uptime at end: $(uptime)"
echo
r() { cat "$work/$1"; }
ratio() { awk -v a="$1" -v b="$2" -v up="$3" 'BEGIN { if (up) printf "%.2fx", a / b; else printf "%.2fx", b / a }'; }
if [[ -n $before ]]; then
  echo "| figure | target | before ($before) | load | after ($after) | load | after / before |"
  echo "|:--|:--|--:|--:|--:|--:|--:|"
  echo "| training, configs/cpu.json, samples/s | >= 1,500 | $(r before.train) | $(r before.train_load) | $(r after.train) | $(r after.train_load) | $(ratio "$(r after.train)" "$(r before.train)" 1) |"
  echo "| actseq predict, test split, samples/s | >= 3,000 | $(r before.predict) | $(r before.predict_load) | $(r after.predict) | $(r after.predict_load) | $(ratio "$(r after.predict)" "$(r before.predict)" 1) |"
  echo "| 50-agent scene, rasters + forward, median ms | <= 10 | $(r before.scene) | $(r before.scene_load) | $(r after.scene) | $(r after.scene_load) | $(ratio "$(r after.scene)" "$(r before.scene)" 0) faster |"
  echo "| (of it: forward + softmax, median ms) | | $(r before.forward) | | $(r after.forward) | | $(ratio "$(r after.forward)" "$(r before.forward)" 0) faster |"
  echo
  same() { cmp -s "$1" "$2" && echo "byte-identical" || echo "DIFFERENT"; }
  echo "weights.pt after the epoch: $(same "$work/before-model/weights.pt" "$work/after-model/weights.pt");" \
    "predictions file: $(same "$work/before.preds.bin" "$work/after.preds.bin")"
else
  echo "| figure | target | $after | load |"
  echo "|:--|:--|--:|--:|"
  echo "| training, configs/cpu.json, samples/s | >= 1,500 | $(r after.train) | $(r after.train_load) |"
  echo "| actseq predict, test split, samples/s | >= 3,000 | $(r after.predict) | $(r after.predict_load) |"
  echo "| 50-agent scene, rasters + forward, median ms | <= 10 | $(r after.scene) | $(r after.scene_load) |"
  echo "| (of it: forward + softmax, median ms) | | $(r after.forward) | |"
fi
