#!/usr/bin/env bash
# The labeler study of step 3: check-labeler on every scenario, several seeds, noise 0 / 0.3 / 0.6 / 1.0 m.
# Simulations and full outputs go to out/labeler-study/; reports, confusion matrices and failure pictures are
# copied to results/labeler/<scenario>/; noise 0, 0.6 and 1.0 again with the smoother's measurement sigma set to
# the noise (0.05 m for clean tracks) in results/labeler/<scenario>/noise_<level>_measurement_sigma_<sigma>/. Usage: scripts/study_labeler.sh [SEEDS] [DURATION_S]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
seeds=${1:-1,2,3}
duration=${2:-300}
actseq=${ACTSEQ:-./build/release/apps/actseq}
[ -x "$actseq" ] || { cmake --preset release >/dev/null && cmake --build --preset release --target actseq; }
for scenario in scenarios/*.json; do
  name=$(basename "$scenario" .json)
  out=out/labeler-study/$name
  "$actseq" sim check-labeler --scenario "$scenario" --seeds "$seeds" --duration "$duration" \
    --noise 0,0.3,0.6,1.0 --out "$out" > /dev/null
  dest=results/labeler/$name
  rm -rf "$dest" && mkdir -p "$dest"
  cp "$out"/report.json "$out"/report.md "$out"/confusion_*.png "$out"/confusion_*.csv "$dest"/
  mkdir -p "$dest/failures" && cp "$out"/failures/noise_0.3/*.png "$dest/failures/" 2>/dev/null || true
  echo "== $name"; sed -n '/## 5 s windows/,/## Whole/p' "$out/report.md" | head -9
  # The defaults assume detector noise of about 0.3 m; a user with cleaner or noisier data sets the smoother's
  # measurement sigma to it (noise level:sigma pairs). Same simulations (copied), one level at a time.
  for pair in 0:0.05 0.6:0.6 1.0:1.0; do
    level=${pair%%:*} sigma=${pair##*:}
    tuned=out/labeler-study/${name}_noise_${level}_sigma_$sigma
    rm -rf "$tuned" && mkdir -p "$tuned" && cp -r "$out/runs" "$tuned/"
    "$actseq" sim check-labeler --scenario "$scenario" --seeds "$seeds" --duration "$duration" --noise "$level" \
      --set smoother.measurement_sigma_m="$sigma" --out "$tuned" > /dev/null
    dir=$dest/noise_${level}_measurement_sigma_$sigma
    mkdir -p "$dir" && cp "$tuned"/report.json "$tuned"/report.md "$dir/"
  done
done
