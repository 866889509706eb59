#!/usr/bin/env bash
# Reference outputs for the step-5 byte-identity check: run with a binary and an output folder.
set -euo pipefail
B=$1; O=$2; M=${M:-$(cd "$(dirname "$0")/../.." && pwd)}
export SUMO_HOME=/usr/share/sumo
mkdir -p $O
$B sim check-labeler --scenario ${S:-$M/scenarios}/intersection4.json --seeds 1,2 --duration 60 --noise 0,0.3 --out $O/check > $O/check.log 2>&1
$B dataset build --sumo --scenario ${S:-$M/scenarios}/arterial.json --samples 1500 --duration 60 --split 2,1,1 --quiet --out $O/ds_sumo > $O/ds_sumo.log 2>&1
$B dataset stats $O/ds_sumo > $O/ds_sumo.stats 2>&1
$B dataset build --argoverse $M/tests/fixtures/dataset_sumo_argoverse --maps $M/tests/fixtures/dataset_sumo_argoverse/map_files --quiet --out $O/ds_av > $O/ds_av.log 2>&1
$B dataset stats $O/ds_av > $O/ds_av.stats 2>&1
echo ok
