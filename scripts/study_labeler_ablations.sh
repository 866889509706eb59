#!/usr/bin/env bash
# Ablations of the realistic recording (issue #9): each part of the driver behaviour alone (in-lane wander, corner
# cutting, tracks cut anywhere), on the simulations of scripts/study_labeler_realistic.sh (run that first: the runs
# are copied from out/labeler-realistic/<scenario>_realistic/runs, so every variant labels the same SUMO paths).
# A scenario copy per part switches the other two off in its "driver_behaviour" object; reports go to
# results/labeler/realistic/ablations/<scenario>_only_<part>/. Resumable: a variant whose report exists is skipped
# unless FORCE=1.
# Usage: scripts/study_labeler_ablations.sh [SEEDS] [DURATION_S]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
seeds=${1:-1,2,3}
duration=${2:-300}
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { cmake --preset release >/dev/null && cmake --build --preset release --target actseq; }
copies=out/labeler-ablations/scenarios
mkdir -p "$copies"
for name in arterial grid_town intersection4; do
  runs=out/labeler-realistic/${name}_realistic/runs
  [ -d "$runs" ] || { echo "no $runs: run scripts/study_labeler_realistic.sh first" >&2; exit 2; }
  for part in wander corner cuts; do
    out=out/labeler-realistic/${name}_only_$part
    dest=results/labeler/realistic/ablations/${name}_only_$part
    if [ -f "$out/report.md" ] && [ "${FORCE:-0}" != 1 ]; then echo "== $name only $part: done"; continue; fi
    # The scenario with the other two parts off; network paths made absolute (the copy lives elsewhere).
    python3 - "scenarios/$name.json" "$part" "$copies/${name}_$part.json" <<'EOF'
import json, os, sys
source, part, target = sys.argv[1:]
scenario = json.load(open(source))
base = os.path.dirname(os.path.abspath(source))
for key, path in scenario["network"].get("plain", {}).items():
    scenario["network"]["plain"][key] = os.path.join(base, path)
off = {
    "wander": {"wander_amplitude_min_m": 0, "wander_amplitude_max_m": 0},
    "corner": {"corner_cut_fraction_min": 0, "corner_cut_fraction_max": 0},
    "cuts": {"cut_start_probability": 0, "cut_end_probability": 0},
}
scenario["driver_behaviour"] = {k: v for other, keys in off.items() if other != part for k, v in keys.items()}
tmp = target + ".tmp"
with open(tmp, "w") as f:
    json.dump(scenario, f, indent=2)
os.replace(tmp, target)
EOF
    rm -rf "$out" && mkdir -p "$out" && cp -r "$runs" "$out/"
    "$actseq" sim check-labeler --scenario "$copies/${name}_$part.json" --seeds "$seeds" --duration "$duration" \
      --noise 0.3 --failure-pictures 0 --out "$out" > /dev/null 2> "$out.log"
    rm -rf "$dest" && mkdir -p "$dest" && cp "$out"/report.json "$out"/report.md "$dest"/
    echo "== $name only $part"
    sed -n '/## 5 s windows/,/## Whole/p' "$out/report.md" | sed -n 5p
  done
done
