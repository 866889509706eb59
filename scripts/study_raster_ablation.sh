#!/usr/bin/env bash
# What the network sees (issue #20 part 3), one ablation row per raster option: configs/cpu.json and each
# configs/ablation/cpu-<name>.json trained on a generated-layout dataset of scripts/study_transfer.sh's recipe (all
# five families, 200,000 training samples, seed 1; every run is a new layout, so the test split's roads are new to
# every model), scored on that test split with and without the calibration each training fits. The dataset is built
# by this commit's actseq, so it records the traffic-light states the traffic-lights row draws (a dataset without
# them is refused for that row). The cpu rows reuse the transfer study's all-family models
# (out/study-transfer/models/all-seed-N) when they were trained on a dataset of the same content hash.
# Resumable and deterministic like study_transfer.sh (same helpers: scripts/lib/study_common.sh).
#
#   scripts/study_raster_ablation.sh [DATASET=out/dataset-raster]
#     SAMPLES=200000 EPOCHS=12 EPOCH_SAMPLES=40000 SEEDS="1" CPU_SEEDS="1 2 3"
#     CONFIGS="forward direction turns lane-change traffic-lights all" BOOTSTRAP=1000 TRANSFER=out/study-transfer
#     WORK=out/study-raster ACTSEQ=path JOBS=2
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
dataset=${1:-out/dataset-raster}
samples=${SAMPLES:-200000}
epochs=${EPOCHS:-12}
epoch_samples=${EPOCH_SAMPLES:-40000}
seeds=${SEEDS:-1}
cpu_seeds=${CPU_SEEDS:-1 2 3}
configs=${CONFIGS:-forward direction turns lane-change traffic-lights all}
bootstrap=${BOOTSTRAP:-1000}
transfer=${TRANSFER:-out/study-transfer}
work=${WORK:-out/study-raster}
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
study_start "$work" scripts/study_raster_ablation.sh "$bootstrap"

echo "== dataset: $dataset ($samples training samples from the five generated layout families)"
run_recorded "$work/dataset.run" "scenarios/generated_*.json" -- "$actseq" dataset build --sumo \
  --scenario scenarios/generated_*.json --samples "$samples" --seed 1 --jobs "${JOBS:-2}" --out "$dataset" --quiet \
  > "$work/dataset.log" 2>&1 || { tail -5 "$work/dataset.log" >&2; exit 1; }
content_hash=$(json_field "$dataset/manifest.json" content_hash)
case " $configs " in
  *" traffic-lights "*) [ -d "$dataset/signals" ] ||
    { echo "$dataset records no traffic-light states (built before they were recorded): the traffic-lights row would draw zeros; rebuild it or leave the row out of CONFIGS" >&2; exit 2; } ;;
esac

# row NAME CONFIG SEED: train (or reuse) one model, score it calibrated and plain on the whole test split.
row() {
  local name=$1 config=$2 seed=$3 model=$work/models/$1
  local reuse=$transfer/models/all-seed-$seed
  if [ "$config" = configs/cpu.json ] && [ "$(epochs_done "$reuse")" -ge "$epochs" ] &&
     [ "$(json_field "$reuse/model.json" dataset_content_hash)" = "$content_hash" ]; then
    model=$reuse  # the transfer study's all-family model: the same samples, config and schedule
  else
    train_model "$model" "$work/$name.train.log" "$config" "$seed" "$epochs" "$epoch_samples"
  fi
  predict_model "$model" "$work/preds/$name.bin"
  predict_model "$model" "$work/preds/$name-plain.bin" --no-calibration
  score_predictions "$work/preds/$name.bin" "$work/eval/$name" "${eval_extra[@]}"
  score_predictions "$work/preds/$name-plain.bin" "$work/eval/$name-plain"
}

for seed in $cpu_seeds; do row "cpu-seed-$seed" configs/cpu.json "$seed"; done
for config in $configs; do
  for seed in $seeds; do row "$config-seed-$seed" "configs/ablation/cpu-$config.json" "$seed"; done
done

/usr/bin/python3 - "$work" "$dataset" "$commit" "$(uptime)" "$configs" "$seeds" "$cpu_seeds" <<'PY'
import statistics, sys
sys.path.insert(0, 'scripts/lib')
from study_metrics import KEYS, headline, interval, spread
work, dataset, commit, load, configs, seeds, cpu_seeds = sys.argv[1:]
rows = [('cpu (the paper\'s input)', 'cpu', cpu_seeds.split())] + [(c, c, seeds.split()) for c in configs.split()]
base = {k: statistics.mean(headline(f'{work}/eval/cpu-seed-{s}')[k] for s in cpu_seeds.split()) for k in KEYS}
lines = ['# Raster options on new road layouts (issue #20 part 3)', '',
         f'Dataset `{dataset}` (test split: generated layouts no model trained on), commit {commit}, '
         f'mean ± sd over seeds; load at the end: `{load}`. Calibrated unless "plain".', '',
         '| config | seeds | ' + ' | '.join(KEYS) + ' | mAP 95 % CI by vehicle | mAP plain | mean ECE plain |',
         '|:--|:--|' + '--:|' * (len(KEYS) + 3)]
for label, name, row_seeds in rows:
    ms = [headline(f'{work}/eval/{name}-seed-{s}') for s in row_seeds]
    plain = [headline(f'{work}/eval/{name}-seed-{s}-plain') for s in row_seeds]
    lines.append(f'| {label} | {" ".join(row_seeds)} | ' + ' | '.join(spread(k, [m[k] for m in ms]) for k in KEYS)
                 + f' | {interval(ms[0])} | {spread("mAP", [m["mAP"] for m in plain])} | '
                 f'{spread("mean ECE", [m["mean ECE"] for m in plain])} |')
    if name != 'cpu':
        lines.append(f'| {label} - cpu | | ' + ' | '.join(
            spread(k, [m[k] - base[k] for m in ms]) for k in KEYS) + ' | | | |')
lines += ['', 'Differences are against the mean of the cpu rows. Each row: `configs/ablation/cpu-<name>.json` '
          '(`results/raster_options/README.md`), trained with the same data, seed and schedule as the cpu row.']
open(f'{work}/report.md', 'w').write('\n'.join(lines) + '\n')
print('\n'.join(lines))
PY
