#!/usr/bin/env bash
# Issue #12, "closing the loop": the prediction-aware ego against SUMO's default driver and an oracle ego, on the same
# scenario, seeds and egos. Per seed three replays (`actseq replay --ego-policy default|prediction|oracle`), the oracle
# fed with the lane changes of the default replay (its lane_changes.csv), and one more prediction replay per
# EXTRA_THRESHOLDS value (prediction-<threshold>/, the threshold's effect); then results/replay_ego/README.md (per-policy
# means with 95 % confidence intervals, paired differences against the default ego), runs.csv and a figure.
# Resumable and deterministic: each replay's folder is cached in out/study-ego/runs/<scenario>-<seed>/<policy>/ and
# redone only when missing, older than its inputs (the actseq binaries, the model, the scenario, for the oracle the
# default replay's lane changes) or made from other inputs; every replay's command, wall time and load are recorded.
# The default and oracle replays predict only every 3 s (their egos ignore predictions; SUMO's traffic does not depend
# on them), the prediction replay every 0.5 s.
#
#   scripts/study_ego.sh [MODEL_DIR=results/models/cpu] [OUT_DIR=results/replay_ego]
#   (SEEDS="1 2 ... 40" DURATION=300 SCENARIO=scenarios/arterial.json THRESHOLD=0.5 EXTRA_THRESHOLDS="0.8"
#    ACTSEQ=path/to/actseq: point it at a copy of the four binaries when others may rebuild during the study)
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # OpenMP threads that spin collapse on a shared machine
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
model=${1:-results/models/cpu}
dest=${2:-results/replay_ego}
seeds=${SEEDS:-$(seq -s ' ' 1 40)}
duration=${DURATION:-300}
scenario=${SCENARIO:-scenarios/arterial.json}
threshold=${THRESHOLD:-0.5}
extra_thresholds=${EXTRA_THRESHOLDS-0.8}  # more prediction arms, prediction-<threshold>/ (empty: none)
work=out/study-ego
python=/usr/bin/python3
[ -f "$model/weights.pt" ] || { echo "no model at $model (weights.pt)" >&2; exit 2; }
mkdir -p "$work/runs"
exec 9> "$work/.lock"  # two runs at once would write into the same replay folders
flock -n 9 || { echo "another scripts/study_ego.sh is running ($work/.lock); wait for it" >&2; exit 1; }
# shellcheck source=scripts/lib/study_common.sh
source scripts/lib/study_common.sh
build_actseq "$work/build.log"  # the numbers must come from the code of this commit
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { echo "no actseq binary at $actseq" >&2; exit 2; }
commit=$(git describe --always --dirty 2>/dev/null || echo unknown)
name=$(basename "$scenario" .json)

# The ego of a seed: the 5th vehicle of one of the two corridor flows (arterial: f0 A -> B, f1 B -> A), alternating
# with the seed so both directions are driven; the same vehicle under each policy (SUMO inserts it identically).
ego_of() { if (( $1 % 2 )); then echo f0.4; else echo f1.4; fi; }

binaries=("$actseq")
for heavy in actseq-sim actseq-torch actseq-replay; do
  [ ! -x "$(dirname "$actseq")/$heavy" ] || binaries+=("$(dirname "$actseq")/$heavy")
done

start_all=$(date +%s)
for seed in $seeds; do
  run=$work/runs/$name-$seed
  mkdir -p "$run"
  ego=$(ego_of "$seed")
  arms=(default prediction oracle)
  for t in $extra_thresholds; do arms+=("prediction-$t"); done
  for arm in "${arms[@]}"; do
    out=$run/$arm
    policy=${arm%%-*}
    arm_threshold=$threshold
    [ "$arm" = "$policy" ] || arm_threshold=${arm#*-}
    inputs=("${binaries[@]}" "$model/weights.pt" "$model/config.json" "$scenario")
    every=3.0
    [ "$policy" != prediction ] || every=0.5
    extra=(--ego-policy "$policy" --cut-in-threshold "$arm_threshold")
    if [ "$policy" = oracle ]; then
      inputs+=("$run/default/lane_changes.csv")
      extra+=(--oracle-reference "$run/default/lane_changes.csv")
    fi
    if up_to_date "$out/ego.json" "$out.run" "${inputs[@]}"; then
      echo "== $name seed $seed $arm: up to date"
      continue
    fi
    echo "== $name seed $seed $arm (ego $ego)"
    rm -f "$out.run"
    run_recorded "$out.run" "${inputs[*]}" -- \
      "$actseq" replay --scenario "$scenario" --model "$model" --ego "$ego" --seed "$seed" --duration "$duration" \
      --every "$every" --radius 50 --no-video --quiet --out "$out" "${extra[@]}"
  done
done
echo "== replays done in $(( $(date +%s) - start_all )) s"

"$python" scripts/study_ego_report.py --work "$work" --out "$dest" --commit "$commit" \
  --command "scripts/study_ego.sh $model $dest (SEEDS=\"$seeds\" DURATION=$duration SCENARIO=$scenario THRESHOLD=$threshold EXTRA_THRESHOLDS=\"$extra_thresholds\"${ACTSEQ:+ ACTSEQ=$ACTSEQ})" \
  --settings "$name, seeds $seeds, $duration s simulated per replay, ego f0.4 (odd seeds) / f1.4 (even seeds); threshold $threshold, target time gap 1.8 s, max deceleration 1.5 m/s^2, horizon 3 s" \
  --notes "$dest/notes.md"
echo "wrote $dest/README.md, $dest/runs.csv and $dest/paired_differences.png"
