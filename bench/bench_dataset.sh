#!/usr/bin/env bash
# Dataset build benchmarks behind results/bench_dataset.md:
#  1. Argoverse layout end to end (read CSV, label the focal agent, write shards) on a SUMO export of >= 20,000
#     files (grid_town, 5 runs of 300 s, disjoint 5 s windows), at 1 and 2 threads (bench_dataset);
#  2. the SUMO build of >= 200,000 training samples (actseq dataset build --sumo), timed with GNU time.
# The machine's load average is printed before and after each: on a shared machine the wall times depend on it.
#
#   bench/bench_dataset.sh [BUILD_DIR] [WORK_DIR]      (defaults: build/release, /tmp/actseq-bench-dataset)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/release}
WORK=${2:-/tmp/actseq-bench-dataset}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
ACTSEQ=$BUILD/apps/actseq
mkdir -p "$WORK"

echo "== export (load: $(cut -d' ' -f1-3 /proc/loadavg))"
if [ ! -f "$WORK/gt-av1/export.json" ]; then
  /usr/bin/time -f "export: %e s wall, %U s user, %M KB peak" \
    "$ACTSEQ" sim export-argoverse --scenario scenarios/grid_town.json --seeds 1,2,3,4,5 --out "$WORK/gt-av1" --quiet
fi

echo "== Argoverse layout build (load: $(cut -d' ' -f1-3 /proc/loadavg))"
"$BUILD/bench/bench_dataset" "$WORK/gt-av1" "$WORK/gt-av1/map_files" --threads 1,2 --breakdown 2000

echo "== SUMO build (load: $(cut -d' ' -f1-3 /proc/loadavg))"
rm -rf "$WORK/sumo"
/usr/bin/time -f "sumo build: %e s wall, %U s user, %S s sys, %M KB peak (largest process)" \
  "$ACTSEQ" dataset build --sumo \
  --scenario scenarios/grid_town.json scenarios/arterial.json scenarios/irregular.json scenarios/intersection4.json \
  --samples 200000 --split 10,1,1 --jobs 2 --threads 2 --quiet --out "$WORK/sumo" > "$WORK/sumo.md"
cat "$WORK/sumo/build_report.json"
echo "== done (load: $(cut -d' ' -f1-3 /proc/loadavg))"
