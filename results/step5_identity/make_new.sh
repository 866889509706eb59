#!/usr/bin/env bash
# The same reference outputs from the current binary with this session's step-6 behaviour switched off
# (driver behaviour off, the partial-change rule at its old gates), to compare with the baseline.
set -euo pipefail
B=$1; O=$2; M=${M:-$(cd "$(dirname "$0")/../.." && pwd)}
export SUMO_HOME=/usr/share/sumo
OLD="--set actions.min_lateral_speed_mps=0.35 --set actions.partial_min_share=0 --set actions.partial_bend_min_share=0"
mkdir -p $O
$B sim check-labeler --scenario $M/scenarios/intersection4.json --no-driver-behaviour $OLD --seeds 1,2 --duration 60 --noise 0,0.3 --out $O/check > $O/check.log 2>&1
$B dataset build --sumo --no-driver-behaviour $OLD --scenario $M/scenarios/arterial.json --samples 1500 --duration 60 --split 2,1,1 --quiet --out $O/ds_sumo > $O/ds_sumo.log 2>&1
$B dataset stats $O/ds_sumo > $O/ds_sumo.stats 2>&1
$B dataset build $OLD --argoverse $M/tests/fixtures/dataset_sumo_argoverse --maps $M/tests/fixtures/dataset_sumo_argoverse/map_files --quiet --out $O/ds_av > $O/ds_av.log 2>&1
$B dataset stats $O/ds_av > $O/ds_av.stats 2>&1
echo ok
