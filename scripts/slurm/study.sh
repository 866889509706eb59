#!/usr/bin/env bash
# A closed-loop study on Slurm (scripts/closed_loop_study.py, issue #21): one array task per run
# (`run-task I`, its reference first where it has one), then the dependent `report` (report.md, summary.json,
# figures). summary.json is byte-identical to the same study run locally (`closed_loop_study.py run`).
#
#   scripts/slurm/study.sh [--actseq PATH] [submit.sh options] -- SPEC.json [--out DIR]
#
#   SPEC.json, --out    as for closed_loop_study.py (DIR default out/closed-loop-studies/<name>, on a file system
#                       every node sees); --array SPEC reruns some tasks alone (their indices: `list`)
#   --actseq PATH       the actseq binary (default $ACTSEQ, else build/release/apps/actseq)
# Example:
#   scripts/slurm/study.sh --partition cpu --time 00:30:00 --mem 2G -- scenarios/studies/closed_loop_benchmark.json \
#     --out /shared/studies/benchmark
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
actseq=${ACTSEQ:-$root/build/release/apps/actseq}
runner=("${PYTHON:-/usr/bin/python3}" "$root/scripts/closed_loop_study.py")
array="" submit=()
while (($#)) && [[ $1 != -- ]]; do
  case $1 in
    --actseq) actseq=$2; shift 2 ;;
    --array) array=$2; shift 2 ;;
    --wait) submit+=("$1"); shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2 ;;
    *) submit+=("$1" "$2"); shift 2 ;;
  esac
done
(($#)) && shift
(($#)) || { echo "study.sh: -- then SPEC.json [--out DIR]" >&2; exit 2; }
spec=$1
shift
if [[ -z $array ]]; then
  # A new array: its indices are this spec's, so its task table (DIR/tasks.json, checked by run-task) is replaced.
  count=$("${runner[@]}" list "$spec" "$@" --actseq "$actseq" --count --write-table)
  ((count > 0)) || { echo "study.sh: the study has no task" >&2; exit 2; }
  array=0-$((count - 1))
fi
echo "tasks $array" >&2
exec "$here/submit.sh" --name actseq-study --array "$array" "${submit[@]}" -- \
  "${runner[@]}" run-task "$spec" '{task}' "$@" --actseq "$actseq" --then "${runner[@]}" report "$spec" "$@" --actseq "$actseq"
