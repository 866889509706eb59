#!/usr/bin/env bash
# Transfer to new road layouts (issue #20 part 2), leave-one-family-out on the generated layouts:
#   1. builds one SUMO dataset from scenarios/generated_*.json (every run a new layout; map keys
#      generated_<family>-seed-<seed>.net.xml, so a family is a map-key prefix);
#   2. for each family F and training seed 1..3: a model trained without F (`train --exclude-maps generated_F-`: its
#      maps leave training and validation) and a model trained on all families, both scored on F's test samples
#      (`eval --maps generated_F-`): held-out vs in-distribution on the same samples;
#   3. the map heuristic on F's test samples (the top-1 the network has to beat on maneuver samples);
#   4. out/study-transfer/report.md: per family mean and spread over the 3 seeds of mAP, AP ll / lr, top-1 and
#      top-1 on maneuver samples (truth not plain cruise), mean ECE, held-out minus in-distribution.
# Spread over vehicles: `eval --bootstrap N` (BOOTSTRAP=0 switches it off: the report then has the spread over seeds
# only).
# Every model is scored calibrated (the calibration its training fitted on its own validation split) and plain
# (--no-calibration), for ECE before and after on held-out layouts (part 4).
# Resumable and deterministic: the dataset build resumes with the same options, a model folder whose model.json has
# all epochs is done, a killed training continues with --resume, predictions / evaluations are redone only when
# missing or older than their inputs. Does not train anything unless run (the lead schedules it).
#
#   scripts/study_transfer.sh [DATASET=out/dataset-transfer]
#     SAMPLES=200000 EPOCHS=12 EPOCH_SAMPLES=40000 SEEDS="1 2 3" FAMILIES="..." BUILD_ONLY=1 ACTSEQ=path JOBS=2
#     WORK=out/study-transfer (models, predictions, evaluations, report.md)
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
dataset=${1:-out/dataset-transfer}
samples=${SAMPLES:-200000}
epochs=${EPOCHS:-12}
epoch_samples=${EPOCH_SAMPLES:-40000}
seeds=${SEEDS:-1 2 3}
families=${FAMILIES:-priority_junction signal_junction merge_road junction_row junction_loop}
bootstrap=${BOOTSTRAP:-1000}
work=${WORK:-out/study-transfer}
python=/usr/bin/python3
mkdir -p "$work/models" "$work/preds" "$work/eval"
exec 9> "$work/.lock"  # two runs at once would train into the same folders
flock -n 9 || { echo "another scripts/study_transfer.sh is running ($work/.lock); wait for it" >&2; exit 1; }
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
build_actseq "$work/build.log"  # the numbers must come from the code of this commit
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { echo "no actseq binary at $actseq" >&2; exit 2; }
commit=$(git describe --always --dirty 2>/dev/null || echo unknown)

scenarios=()
for family in $families; do scenarios+=("scenarios/generated_$family.json"); done
echo "== dataset: $dataset ($samples training samples from ${#scenarios[@]} layout families)"
run_recorded "$work/dataset.run" "${scenarios[*]}" -- "$actseq" dataset build --sumo --scenario "${scenarios[@]}" \
  --samples "$samples" --seed 1 --jobs "${JOBS:-2}" --out "$dataset" --quiet > "$work/dataset.log" 2>&1 ||
  { tail -5 "$work/dataset.log" >&2; exit 1; }
[ -z "${BUILD_ONLY:-}" ] || { cat "$work/dataset.log"; exit 0; }

eval_extra=()
[ "$bootstrap" = 0 ] || eval_extra=(--bootstrap "$bootstrap")

# score NAME FAMILY: the predictions of model NAME on the test split (once, calibrated and plain), scored on FAMILY's
# samples (the calibrated ones with the bootstrap by vehicle).
score() {
  local name=$1 family=$2
  predict_model "$work/models/$name" "$work/preds/$name.bin"
  predict_model "$work/models/$name" "$work/preds/$name-plain.bin" --no-calibration
  score_predictions "$work/preds/$name.bin" "$work/eval/$name-on-$family" --maps "generated_$family-" "${eval_extra[@]}"
  score_predictions "$work/preds/$name-plain.bin" "$work/eval/$name-plain-on-$family" --maps "generated_$family-"
}

# train NAME SEED OPTIONS...: one model on configs/cpu.json, resumed when killed.
train() {
  local name=$1 seed=$2
  shift 2
  train_model "$work/models/$name" "$work/$name.train.log" configs/cpu.json "$seed" "$epochs" "$epoch_samples" "$@"
}

for seed in $seeds; do
  train "all-seed-$seed" "$seed"
  for family in $families; do
    train "without-$family-seed-$seed" "$seed" --exclude-maps "generated_$family-"
    score "all-seed-$seed" "$family"
    score "without-$family-seed-$seed" "$family"
  done
done
for family in $families; do
  scored=$work/eval/map-heuristic-on-$family
  up_to_date "$scored/metrics.json" "$scored.run" "$dataset/manifest.json" && continue
  run_recorded "$scored.run" "$dataset/manifest.json" -- "$actseq" eval --data "$dataset" --split test \
    --baseline map --maps "generated_$family-" "${eval_extra[@]}" --out "$scored" > "$scored.log" 2>&1 ||
    { tail -5 "$scored.log" >&2; exit 1; }
done

"$python" - "$work" "$dataset" "$commit" "$(uptime)" "$families" "$seeds" <<'PY'
import statistics, sys
sys.path.insert(0, 'scripts/lib')
from study_metrics import headline, interval, spread
work, dataset, commit, load, families, seeds = sys.argv[1:]
families, seeds = families.split(), seeds.split()
keys = ['mAP', 'AP ll', 'AP lr', 'top-1', 'maneuver top-1', 'mean ECE']

lines = ['# Leave-one-family-out on generated layouts (issue #20 part 2)', '',
         f'Dataset `{dataset}`, commit {commit}, seeds {" ".join(seeds)} (mean ± sd over seeds); load at the end: `{load}`.',
         'Calibrated predictions (the calibration each training fitted on its own validation split); "plain": the '
         'same models without it.', '',
         '| held-out family | model | test samples | ' + ' | '.join(keys) + ' | mAP plain | mean ECE plain | '
         f'mAP 95 % CI by vehicle (seed {seeds[0]}) |', '|:--|:--|--:|' + '--:|' * (len(keys) + 3)]
for f in families:
    rows = {'trained on all families': 'all-seed-{}', 'trained without it': f'without-{f}-seed-{{}}'}
    ms, plain = {}, {}
    for label, name in rows.items():
        ms[label] = [headline(f'{work}/eval/{name.format(s)}-on-{f}') for s in seeds]
        plain[label] = [headline(f'{work}/eval/{name.format(s)}-plain-on-{f}') for s in seeds]
        lines.append(f'| {f} | {label} | {ms[label][0]["samples"]} | '
                     + ' | '.join(spread(k, [m[k] for m in ms[label]]) for k in keys)
                     + f' | {spread("mAP", [m["mAP"] for m in plain[label]])} | '
                     f'{spread("mean ECE", [m["mean ECE"] for m in plain[label]])} | {interval(ms[label][0])} |')
    held, ind = ms['trained without it'], ms['trained on all families']
    lines.append(f'| {f} | **held-out - in-distribution** | | '
                 + ' | '.join(spread(k, [h[k] - i[k] for h, i in zip(held, ind)]) for k in keys) + ' | | | |')
    h = headline(f'{work}/eval/map-heuristic-on-{f}')
    lines.append(f'| {f} | map heuristic | {h["samples"]} | ' + ' | '.join(spread(k, [h[k]]) for k in keys)
                 + f' | | | {interval(h)} |')
lines += ['', 'Targets (issue #20): held-out mAP within 5 points of in-distribution, AP ll / lr within 15 %, '
          'maneuver top-1 above the map heuristic, mean ECE <= 0.02 held out with AP within 1 point of plain. '
          f'Bootstrap intervals by vehicle are in each `{work}/eval/*/metrics.json`.']
open(f'{work}/report.md', 'w').write('\n'.join(lines) + '\n')
print('\n'.join(lines))
PY
