#!/usr/bin/env bash
# The candidate for the pretrained CPU-default model (issue #20 part 5) and the check that decides whether it
# replaces results/models/cpu:
#   1. one SUMO dataset of the four named scenarios and the five generated layout families, from seed 1001 on
#      (runs the current model never saw; generated layouts unlike those of scripts/study_transfer.sh);
#   2. configs/cpu.json with the paper's schedule (50 epochs of 40,000 samples, learning rate halved every 10) for
#      3 seeds, without the held-out family (HOLDOUT: its maps leave training, validation and calibration);
#   3. the candidates and the current model, calibrated, on the test samples of the held-out family (roads of a
#      kind neither model saw) and on the whole test split, with intervals by vehicle;
#   4. out/study-pretrained/report.md: every seed, the spread, and the seed chosen by validation mAP (never by
#      test); "replace: yes" only if the chosen seed's held-out mAP interval lies above the current model's mAP.
# REPLACE=1 then copies the chosen model's files into results/models/cpu (its README is written by hand).
# Resumable and deterministic (scripts/lib/study_common.sh): a killed training continues with --resume.
#
#   scripts/study_pretrained.sh [DATASET=out/dataset-default]
#     SAMPLES=300000 EPOCHS=50 EPOCH_SAMPLES=40000 SEEDS="1 2 3" HOLDOUT=junction_loop BOOTSTRAP=1000
#     CURRENT=results/models/cpu WORK=out/study-pretrained ACTSEQ=path REPLACE=1
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
dataset=${1:-out/dataset-default}
samples=${SAMPLES:-300000}
epochs=${EPOCHS:-50}
epoch_samples=${EPOCH_SAMPLES:-40000}
seeds=${SEEDS:-1 2 3}
holdout=${HOLDOUT:-junction_loop}
bootstrap=${BOOTSTRAP:-1000}
current=${CURRENT:-results/models/cpu}
work=${WORK:-out/study-pretrained}
[ -f "scenarios/generated_$holdout.json" ] || { echo "HOLDOUT=$holdout: no scenarios/generated_$holdout.json" >&2; exit 2; }
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
study_start "$work" scripts/study_pretrained.sh "$bootstrap"

scenarios=(scenarios/grid_town.json scenarios/arterial.json scenarios/irregular.json scenarios/intersection4.json
           scenarios/generated_*.json)
echo "== dataset: $dataset ($samples training samples, ${#scenarios[@]} scenarios, seeds from 1001)"
run_recorded "$work/dataset.run" "${scenarios[*]}" -- "$actseq" dataset build --sumo --scenario "${scenarios[@]}" \
  --samples "$samples" --split 10,1,1 --seed 1001 --jobs "${JOBS:-2}" --out "$dataset" --quiet \
  > "$work/dataset.log" 2>&1 || { tail -5 "$work/dataset.log" >&2; exit 1; }

# scored NAME MODEL: the model's calibrated predictions, scored on the held-out family and on the whole test split.
scored() {
  local name=$1 model=$2
  predict_model "$model" "$work/preds/$name.bin"
  score_predictions "$work/preds/$name.bin" "$work/eval/$name-on-holdout" --maps "generated_$holdout-" \
    "${eval_extra[@]}"
  score_predictions "$work/preds/$name.bin" "$work/eval/$name-on-all" "${eval_extra[@]}"
}

scored current "$current"
for seed in $seeds; do
  train_model "$work/models/seed-$seed" "$work/seed-$seed.train.log" configs/cpu.json "$seed" "$epochs" \
    "$epoch_samples" --exclude-maps "generated_$holdout-"
  scored "seed-$seed" "$work/models/seed-$seed"
done

chosen=$(/usr/bin/python3 - "$work" "$dataset" "$commit" "$(uptime)" "$seeds" "$holdout" "$current" <<'PY'
import json, statistics, sys
sys.path.insert(0, 'scripts/lib')
from study_metrics import KEYS, headline, interval, spread
work, dataset, commit, load, seeds, holdout, current = sys.argv[1:]
seeds = seeds.split()
val = {s: json.load(open(f'{work}/models/seed-{s}/model.json'))['val_mean_ap'] for s in seeds}
chosen = max(seeds, key=lambda s: (val[s], -int(s)))
lines = ['# The candidate pretrained model (issue #20 part 5)', '',
         f'Dataset `{dataset}`, commit {commit}, held-out family `{holdout}` (out of training, validation and '
         f'calibration); load at the end: `{load}`. Calibrated predictions; AP and top-1 in %.', '']
for where, title in (('holdout', f'test samples of the held-out family `{holdout}`'), ('all', 'whole test split')):
    lines += [f'## On the {title}', '', '| model | val mAP | ' + ' | '.join(KEYS) + ' | mAP 95 % CI by vehicle |',
              '|:--|--:|' + '--:|' * (len(KEYS) + 1)]
    rows = [(f'current (`{current}`)', 'current', '-')] + [(f'seed {s}', f'seed-{s}', f'{100 * val[s]:.1f}') for s in seeds]
    for label, name, v in rows:
        m = headline(f'{work}/eval/{name}-on-{where}')
        lines.append(f'| {label} | {v} | ' + ' | '.join(spread(k, [m[k]]) for k in KEYS) + f' | {interval(m)} |')
    ms = [headline(f'{work}/eval/seed-{s}-on-{where}') for s in seeds]
    lines += [f'| seeds, mean ± sd | | ' + ' | '.join(spread(k, [m[k] for m in ms]) for k in KEYS) + ' | |', '']
cur = headline(f'{work}/eval/current-on-holdout')
new = headline(f'{work}/eval/seed-{chosen}-on-holdout')
beats = new['ci'] is not None and 100 * new['ci'][0] > cur['mAP']
lines += [f'Chosen by validation mAP: seed {chosen}. Held-out mAP {new["mAP"]:.1f} [{interval(new)}] vs the current '
          f'model\'s {cur["mAP"]:.1f}: **replace: {"yes" if beats else "no"}** (the chosen model\'s interval must lie '
          'above the current model\'s mAP).']
open(f'{work}/report.md', 'w').write('\n'.join(lines) + '\n')
print('\n'.join(lines), file=sys.stderr)
print(chosen if beats else '')
PY
)
if [ -n "${REPLACE:-}" ]; then
  [ -n "$chosen" ] || { echo "the candidate does not beat $current on held-out layouts: not replaced" >&2; exit 1; }
  model=$work/models/seed-$chosen
  cp "$model"/{config.json,weights.pt,calibration.json,log.csv,curves.png,model.json} "$current/"
  "$actseq" dataset stats "$dataset" > "$current/table1.md"
  echo "$current: replaced by seed $chosen ($(du -sh "$current" | cut -f1)); update its README.md"
fi
