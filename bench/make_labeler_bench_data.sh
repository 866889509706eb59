#!/usr/bin/env bash
# Realistic input for bench_labeler: a SUMO 10x10 grid (3 lanes per direction, rotated 30 degrees), random
# traffic for 10 minutes, every vehicle's front-bumper trace converted to its centre and cut into 5 s windows
# (50 steps at 10 Hz) of Argoverse CSV with 0.3 m Gaussian position noise, one file per window.
# Usage: bench/make_labeler_bench_data.sh [OUT_DIR] [SIM_SECONDS]   (default build/bench_labeler_data, 600)
set -euo pipefail
out=${1:-build/bench_labeler_data}
sim_s=${2:-600}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cd "$out"

netgenerate --grid --grid.number 10 --grid.length 120 --grid.attach-length 100 --default.lanenumber 3 \
  --default.speed 13.89 --default-junction-type traffic_light --no-turnarounds --seed 7 \
  --output-file grid_raw.net.xml >netgenerate.log 2>&1
netconvert --sumo-net-file grid_raw.net.xml --proj.rotate 30 --output-file grid.net.xml >netconvert.log 2>&1
python3 "$SUMO_HOME/tools/randomTrips.py" -n grid.net.xml -o trips.xml -r routes.rou.xml --seed 7 \
  --begin 0 --end "$sim_s" --period 0.25 --fringe-factor 5 --min-distance 300 --validate >randomtrips.log 2>&1
sumo -n grid.net.xml -r routes.rou.xml --step-length 0.1 --lanechange.duration 3 --seed 7 --end "$sim_s" \
  --no-step-log --time-to-teleport 300 --fcd-output fcd.xml >sumo.log 2>&1
python3 "$here/fcd_to_argoverse_windows.py" fcd.xml windows --window-steps 50 --noise 0.3 --seed 7 --vehicle-length 5
rm -f fcd.xml  # ~0.5 GB for 10 minutes of traffic; the windows are what the benchmark reads
echo "wrote $(ls windows | wc -l) windows to $out/windows (map $out/grid.net.xml)"
