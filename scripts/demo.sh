#!/usr/bin/env bash
# The main job, end to end on generated data (no external data needed). Output in out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target actseq
actseq=./build/release/apps/actseq
out=out/demo
mkdir -p "$out"
echo "== generating a rotated 4x4 SUMO grid town"
netgenerate --grid --grid.number 4 --grid.length 120 --default.lanenumber 2 --tls.guess true --seed 1 \
  -o "$out/grid.raw.net.xml" >/dev/null
netconvert -s "$out/grid.raw.net.xml" --proj.rotate 23 -o "$out/grid.net.xml" >/dev/null
echo "== actseq map info"
"$actseq" map info "$out/grid.net.xml"
"$actseq" map render "$out/grid.net.xml" --out "$out/grid.png"
echo "== wrote $out/grid.png"
