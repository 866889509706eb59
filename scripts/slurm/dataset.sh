#!/usr/bin/env bash
# A SUMO dataset build on Slurm: one array task per unit (a simulation run with its derived seed: `actseq dataset
# build --sumo ... --unit N`), then the dependent merge (`--merge`) that verifies every staged shard, finalizes the
# dataset and prints its content hash. The dataset is byte-identical to the same command run locally.
#
#   scripts/slurm/dataset.sh [--rounds K | --array SPEC] [submit.sh options] -- DATASET_BUILD_OPTIONS...
#
#   DATASET_BUILD_OPTIONS  those of `actseq dataset build --sumo` (--scenario, --samples, --out, ...), as for a
#                          local build; OUT (and --work) must be on a file system every node sees
#   --rounds K             submit the units of the first K rounds (default 1; a round is one split cycle of every
#                          scenario). When they hold fewer than --samples train samples the merge fails naming the
#                          next round's units: submit again with a larger K (staged units are not redone)
#   --array SPEC           submit these units instead (rerun failed tasks alone: --array 7,12)
#   --actseq PATH          the actseq binary (default $ACTSEQ, else build/release/apps/actseq)
# submit.sh's options set partition, time, memory, logs and --wait. Example:
#   scripts/slurm/dataset.sh --rounds 2 --partition cpu --mem 2G -- --scenario scenarios/grid_town.json \
#     --samples 20000 --out /shared/datasets/grid
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
actseq=${ACTSEQ:-$root/build/release/apps/actseq}
rounds=1 array="" submit=()
while (($#)) && [[ $1 != -- ]]; do
  case $1 in
    --rounds) rounds=$2; shift 2 ;;
    --array) array=$2; shift 2 ;;
    --actseq) actseq=$2; shift 2 ;;
    --wait) submit+=("$1"); shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2 ;;
    *) submit+=("$1" "$2"); shift 2 ;;
  esac
done
(($#)) && shift
(($#)) || { echo "dataset.sh: -- then the options of actseq dataset build --sumo" >&2; exit 2; }
build=("$actseq" dataset build --sumo "$@")
# The unit numbers come from the build itself (its run plan), so they are those the merge will look for.
[[ -n $array ]] || array=$("${build[@]}" --units-of-rounds "$rounds")
echo "units $array" >&2
exec "$here/submit.sh" --name actseq-dataset --array "$array" "${submit[@]}" -- "${build[@]}" --quiet --unit '{task}' \
  --then "${build[@]}" --merge
