#!/usr/bin/env bash
# Transfer to new road layouts (issue #20 part 2), leave-one-family-out on the generated layouts:
#   1. builds one SUMO dataset from scenarios/generated_*.json (every run a new layout; map keys
#      generated_<family>-seed-<seed>.net.xml, so a family is a map-key prefix);
#   2. for each family F and training seed 1..3: a model trained without F (`train --exclude-maps generated_F-`: its
#      maps leave training and validation) and a model trained on all families, both scored on F's test samples
#      (`eval --maps generated_F-`): held-out vs in-distribution on the same samples;
#   3. the map heuristic on F's test samples (the top-1 the network has to beat on maneuver samples);
#   4. out/study-transfer/report.md: per family mean and spread over the 3 seeds of mAP, AP ll / lr, top-1 and
#      top-1 on maneuver samples (truth not plain cruise), held-out minus in-distribution.
# Spread over vehicles: `eval --bootstrap N` is passed when this actseq's eval has it (BOOTSTRAP=0 switches it off);
# otherwise the report has the spread over seeds only.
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
if [ "$bootstrap" != 0 ] && "$actseq" eval --help 2>&1 | grep -q -- '--bootstrap'; then
  eval_extra=(--bootstrap "$bootstrap")
fi

# train NAME SEED OPTIONS...: one model, resumed when killed.
train() {
  local name=$1 seed=$2; shift 2
  local model=$work/models/$name done_epochs
  done_epochs=$("$python" -c "import json,sys; print(json.load(open(sys.argv[1])).get('epochs_done', 0))" \
                "$model/model.json" 2>/dev/null || echo 0)
  if [ "$done_epochs" -ge "$epochs" ]; then echo "== $name: trained ($epochs epochs)"; return; fi
  local resume=()
  [ -f "$model/config.json" ] && resume=(--resume)
  echo "== $name: training ($done_epochs of $epochs epochs done) -> $work/$name.train.log"
  run_recorded "$work/$name.train.run" "$dataset/manifest.json" -- "$actseq" train --data "$dataset" \
    --config configs/cpu.json --out "$model" --seed "$seed" --epochs "$epochs" --epoch-samples "$epoch_samples" \
    "$@" "${resume[@]}" >> "$work/$name.train.log" 2>&1 || { tail -5 "$work/$name.train.log" >&2; exit 1; }
}

# score NAME FAMILY: predictions of model NAME on the test split (once), scored on FAMILY's samples.
score() {
  local name=$1 family=$2
  local preds=$work/preds/$name.bin scored=$work/eval/$name-on-$family
  if ! up_to_date "$preds" "$work/$name.predict.run" "$work/models/$name/weights.pt" "$dataset/manifest.json"; then
    run_recorded "$work/$name.predict.run" "$work/models/$name/weights.pt $dataset/manifest.json" -- \
      "$actseq" predict --model "$work/models/$name" --data "$dataset" --split test --out "$preds" \
      > "$work/$name.predict.log" 2>&1
  fi
  up_to_date "$scored/metrics.json" "$scored.run" "$preds" && return
  run_recorded "$scored.run" "$preds" -- "$actseq" eval --data "$dataset" --split test --predictions "$preds" \
    --maps "generated_$family-" "${eval_extra[@]}" --out "$scored" > "$scored.log" 2>&1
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
    --baseline map --maps "generated_$family-" "${eval_extra[@]}" --out "$scored" > "$scored.log" 2>&1
done

"$python" - "$work" "$dataset" "$commit" "$(uptime)" "$families" "$seeds" <<'PY'
import json, statistics, sys
work, dataset, commit, load, families, seeds = sys.argv[1:]
families, seeds = families.split(), seeds.split()

def metrics(name):
    m = json.load(open(f'{work}/eval/{name}/metrics.json'))
    maneuver = [v for k, v in m['per_sequence'].items() if k != 'c']
    count = sum(v['count'] for v in maneuver)
    return {'samples': m['samples'], 'mAP': 100 * m['mean_ap'], 'AP ll': 100 * m['ap']['ll'],
            'AP lr': 100 * m['ap']['lr'], 'top-1': 100 * m['top1'],
            'maneuver top-1': 100 * sum(v['count'] * v['top1'] for v in maneuver) / count if count else float('nan'),
            'ci': m.get('bootstrap', {}).get('mean_ap')}

def ci(m):  # the 95 % interval of mAP over vehicles (eval --bootstrap), or '-'
    return f'{100 * m["ci"][0]:.1f}-{100 * m["ci"][1]:.1f}' if m['ci'] else '-'

def spread(values):
    return f'{statistics.mean(values):.1f} ± {statistics.stdev(values):.1f}' if len(values) > 1 else f'{values[0]:.1f}'

keys = ['mAP', 'AP ll', 'AP lr', 'top-1', 'maneuver top-1']
lines = ['# Leave-one-family-out on generated layouts (issue #20 part 2)', '',
         f'Dataset `{dataset}`, commit {commit}, seeds {" ".join(seeds)} (mean ± sd over seeds); load at the end: `{load}`.',
         '', '| held-out family | model | test samples | ' + ' | '.join(keys) + ' | mAP 95 % CI by vehicle (seed ' + seeds[0] + ') |',
         '|:--|:--|--:|' + '--:|' * (len(keys) + 1)]
for f in families:
    rows = {'trained on all families': [metrics(f'all-seed-{s}-on-{f}') for s in seeds],
            'trained without it': [metrics(f'without-{f}-seed-{s}-on-{f}') for s in seeds]}
    for label, ms in rows.items():
        lines.append(f'| {f} | {label} | {ms[0]["samples"]} | ' + ' | '.join(spread([m[k] for m in ms]) for k in keys) + f' | {ci(ms[0])} |')
    per_key = {k: [rows['trained without it'][i][k] - rows['trained on all families'][i][k] for i in range(len(seeds))] for k in keys}
    lines.append(f'| {f} | **held-out - in-distribution** | | ' + ' | '.join(spread(per_key[k]) for k in keys) + ' | |')
    h = metrics(f'map-heuristic-on-{f}')
    lines.append(f'| {f} | map heuristic | {h["samples"]} | ' + ' | '.join(f'{h[k]:.1f}' for k in keys) + f' | {ci(h)} |')
lines += ['', 'Targets (issue #20): held-out mAP within 5 points of in-distribution, AP ll / lr within 15 %, '
          'maneuver top-1 above the map heuristic. Bootstrap intervals by vehicle, where eval wrote them, are in each '
          f'`{work}/eval/*/metrics.json`.']
open(f'{work}/report.md', 'w').write('\n'.join(lines) + '\n')
print('\n'.join(lines))
PY
