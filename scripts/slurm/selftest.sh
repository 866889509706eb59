#!/usr/bin/env bash
# The Slurm path end to end on this machine: starts a single-node Slurm in a temp folder (local_cluster.sh), builds
# a small SUMO dataset locally and as a job array + merge (dataset.sh; a missing unit refused by the merge, then
# rerun alone) and compares them byte for byte (content hash included); with --study, also runs a tiny closed-loop study (2 seeds x 3 arms, 20 s) locally and as an array +
# report (study.sh) and compares summary.json. Stops the daemons it started, whatever happens.
#
#   scripts/slurm/selftest.sh [--study] [--keep] [--actseq PATH]
#
# Exit 0: equal; 1: a difference or a failed job; 77: slurm-wlm or munge missing (scripts/slurm/install-slurm.sh).
# About 30 s for the dataset on the 2-core VM (3 runs of intersection4, 60 s each), a minute more with --study.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
actseq=${ACTSEQ:-$root/build/release/apps/actseq}
study=0 keep=0
while (($#)); do
  case $1 in
    --study) study=1; shift ;;
    --keep) keep=1; shift ;;
    --actseq) actseq=$2; shift 2 ;;
    *) echo "usage: $0 [--study] [--keep] [--actseq PATH]" >&2; exit 2 ;;
  esac
done
for program in munged slurmctld slurmd sbatch; do
  command -v "$program" >/dev/null || { echo "selftest: $program not installed: skipped" >&2; exit 77; }
done
[[ -x $actseq ]] || { echo "selftest: no actseq binary at $actseq (--actseq)" >&2; exit 1; }
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo} OMP_WAIT_POLICY=PASSIVE ACTSEQ=$actseq

work=$(mktemp -d /tmp/actseq-slurm-selftest.XXXXXX)
finish() {
  "$here/local_cluster.sh" stop "$work/cluster" 2>/dev/null || true
  if ((keep)); then echo "selftest: kept $work" >&2; else rm -rf "$work"; fi
}
trap finish EXIT
eval "$("$here/local_cluster.sh" start "$work/cluster")"
cd "$work"

fail=0
build=(--scenario "$root/scenarios/intersection4.json" --duration 60 --split "1,1,1" --samples 1)
"$actseq" dataset build --sumo "${build[@]}" --quiet --out local >local.md 2>local.log
# Units 0 and 2 first, as if task 1 had failed: the merge must refuse, naming unit 1; then unit 1 alone and a new
# merge. 1 CPU and 256 MB per task: the single node runs two tasks at once.
array_build() { "$here/dataset.sh" --wait --mem 256M --merge-mem 512M --logs logs "$@" -- "${build[@]}" --out array; }
if array_build --array 0,2 >submit-1.log 2>&1 || ! grep -q "lacks units 1 " logs/actseq-dataset-merge-*.out; then
  echo "selftest: the merge without unit 1 did not refuse naming it:" >&2
  cat submit-1.log logs/*.out >&2
  exit 1
fi
if ! array_build --array 1 >submit-2.log 2>&1; then
  echo "selftest: the array build failed:" >&2
  cat submit-2.log logs/*.out >&2
  exit 1
fi
echo "selftest: dataset: the merge without unit 1 refused naming it; unit 1 rerun alone, the merge completed"
content_hash() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["content_hash"])' "$1"; }
if diff -r -x build_report.json local array >/dev/null; then
  echo "selftest: dataset: the array build equals the local one byte for byte (content hash $(content_hash array/manifest.json))"
else
  echo "selftest: dataset: the array build differs from the local one:" >&2
  diff -r -x build_report.json -q local array >&2 || true
  fail=1
fi

if ((study)); then
  cat >tiny.json <<EOF
{"name": "slurm-selftest", "scenarios": [{"file": "scenarios/closed_loop_merge.json", "egos": ["f0.0"], "duration_s": 20}],
 "seeds": [101, 103], "model": "results/models/cpu", "replay_options": ["--every", "3"], "resamples": 2000,
 "arms": [{"name": "default", "policy": "default"},
          {"name": "oracle", "policy": "oracle", "options": ["--look-behind", "15"]},
          {"name": "network", "policy": "prediction", "options": ["--every", "2", "--cut-in-threshold", "0.25"]}]}
EOF
  runner=(/usr/bin/python3 "$root/scripts/closed_loop_study.py")
  (cd "$root" && "${runner[@]}" run "$work/tiny.json" --out "$work/study-local" --jobs 2 --actseq "$actseq") \
    >study-local.log 2>&1 || { echo "selftest: the local study failed:" >&2; cat study-local.log >&2; exit 1; }
  # The spec names files relative to the source tree: the array's commands run there too (submit.sh's --chdir).
  if ! (cd "$root" && "$here/study.sh" --wait --mem 1G --logs "$work/study-logs" -- "$work/tiny.json" \
    --out "$work/study-array") >study-submit.log 2>&1; then
    echo "selftest: the array study failed:" >&2
    cat study-submit.log "$work"/study-logs/*.out >&2
    exit 1
  fi
  if cmp -s study-local/summary.json study-array/summary.json; then
    echo "selftest: study: the array's summary.json equals the local one byte for byte"
  else
    echo "selftest: study: the array's summary.json differs from the local one" >&2
    fail=1
  fi
fi
exit "$fail"
