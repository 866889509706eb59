#!/usr/bin/env bash
# The step-3 labeler study rerun on the realistic recording of issue #9 (driver behaviour on: in-lane wander, corner
# cutting, tracks cut anywhere) at 0.3 m noise, and on the same simulations with --no-driver-behaviour, so the
# change of the recording and the change of the labeler can be told apart. Outputs go to out/labeler-realistic/;
# reports and confusion matrices to results/labeler/realistic/<scenario>/ and .../step3_recording/<scenario>/.
# The step-3 numbers in results/labeler/<scenario>/ are left as they are.
# Usage: scripts/study_labeler_realistic.sh [SEEDS] [DURATION_S]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
seeds=${1:-1,2,3}
duration=${2:-300}
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { cmake --preset release >/dev/null && cmake --build --preset release --target actseq; }
for scenario in scenarios/*.json; do
  name=$(basename "$scenario" .json)
  for variant in realistic step3_recording; do
    out=out/labeler-realistic/${name}_$variant
    flags=()
    if [ "$variant" = step3_recording ]; then
      flags=(--no-driver-behaviour)
      # The same simulations (they are noise-free and do not depend on the recording model).
      if [ -d "out/labeler-realistic/${name}_realistic/runs" ] && [ ! -d "$out/runs" ]; then
        mkdir -p "$out" && cp -r "out/labeler-realistic/${name}_realistic/runs" "$out/"
      fi
    fi
    "$actseq" sim check-labeler --scenario "$scenario" --seeds "$seeds" --duration "$duration" --noise 0.3 \
      "${flags[@]}" --out "$out" > /dev/null
    dest=results/labeler/$variant/$name
    rm -rf "$dest" && mkdir -p "$dest"
    cp "$out"/report.json "$out"/report.md "$out"/confusion_*.png "$out"/confusion_*.csv "$dest"/
    if [ "$variant" = realistic ]; then
      mkdir -p "$dest/failures" && cp "$out"/failures/noise_0.3/*.png "$dest/failures/" 2>/dev/null || true
    fi
    echo "== $name $variant"
    sed -n '/## 5 s windows/,/## Whole/p' "$out/report.md" | head -9
  done
done
