#!/usr/bin/env bash
# Submits one actseq job array and its dependent merge: the task command once per array index (every argument
# "{task}" replaced by the index), then the merge command once every task succeeded (--dependency=afterok; a failed
# or cancelled task cancels the merge, --kill-on-invalid-dep). dataset.sh and study.sh build their commands on it.
#
#   scripts/slurm/submit.sh --array 0-29 [options] -- TASK_COMMAND... --then MERGE_COMMAND...
#
# Options (sbatch's meaning; defaults fit one SUMO run or one replay per task):
#   --name NAME          job name prefix (default actseq); tasks are NAME-tasks, the merge NAME-merge
#   --partition P        partition of both jobs (default: the cluster's default)
#   --time T             time limit per task (default 01:00:00)     --merge-time T  the merge's (default 02:00:00)
#   --mem M              memory per task (default 2G)               --merge-mem M   the merge's (default 4G)
#   --cpus N             CPUs per task (default 1)
#   --max-running K      at most K tasks at once (sbatch --array=SPEC%K)
#   --logs DIR           Slurm's output files, NAME-tasks-<job>_<index>.out and NAME-merge-<job>.out (default
#                        slurm-logs/); must be on the shared file system like the outputs
#   --wait               return when the merge ends, with its exit status (sbatch --wait)
# Prints "tasks <job id>" and "merge <job id>" on stdout. Commands run in the current folder (--chdir).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
array="" name=actseq partition="" task_time=01:00:00 merge_time=02:00:00 task_mem=2G merge_mem=4G cpus=1
max_running="" logs=slurm-logs wait=""
usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2; }
while (($#)); do
  case $1 in
    --array) array=$2; shift 2 ;;
    --name) name=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) task_time=$2; shift 2 ;;
    --merge-time) merge_time=$2; shift 2 ;;
    --mem) task_mem=$2; shift 2 ;;
    --merge-mem) merge_mem=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --max-running) max_running=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    --wait) wait=--wait; shift ;;
    --) shift; break ;;
    -h | --help) usage ;;
    *) echo "submit.sh: unknown option $1" >&2; usage ;;
  esac
done
[[ $array =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] || { echo "submit.sh: --array SPEC (e.g. 0-29 or 3,7)" >&2; exit 2; }
task=() merge=()
while (($#)) && [[ $1 != --then ]]; do task+=("$1"); shift; done
(($#)) && shift
merge=("$@")
((${#task[@]} && ${#merge[@]})) || { echo "submit.sh: -- TASK_COMMAND... --then MERGE_COMMAND..." >&2; exit 2; }

mkdir -p "$logs"
common=(--parsable --chdir="$PWD")
[[ -n $partition ]] && common+=(--partition="$partition")
spec=$array${max_running:+%$max_running}
tasks=$(sbatch "${common[@]}" --job-name="$name-tasks" --array="$spec" --time="$task_time" --mem="$task_mem" \
  --cpus-per-task="$cpus" --output="$logs/$name-tasks-%A_%a.out" "$here/array_task.sbatch" "${task[@]}")
tasks=${tasks%%;*}
echo "tasks $tasks"
# The merge's id is printed before it runs: with --wait sbatch blocks until the merge has ended.
merge_out=$(mktemp)
sbatch "${common[@]}" --job-name="$name-merge" --dependency="afterok:$tasks" --kill-on-invalid-dep=yes \
  --time="$merge_time" --mem="$merge_mem" --cpus-per-task=1 --output="$logs/$name-merge-%j.out" $wait \
  "$here/merge.sbatch" "${merge[@]}" >"$merge_out" &
sbatch_pid=$!
for _ in $(seq 300); do [[ -s $merge_out ]] && break; kill -0 "$sbatch_pid" 2>/dev/null || break; sleep 0.1; done
echo "merge $(head -n1 "$merge_out" | cut -d';' -f1)"
status=0
wait "$sbatch_pid" || status=$?
rm -f "$merge_out"
exit "$status"
