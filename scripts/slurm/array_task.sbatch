#!/usr/bin/env bash
# One task of an actseq job array (submit.sh): runs the command given, every argument "{task}" replaced by this
# task's index. A task is a pure function of its index and the command, so rerunning one alone (sbatch --array=7)
# redoes just that unit; the commands skip work that is complete already.
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?not a job array task (sbatch --array)}"
args=()
for arg in "$@"; do args+=("${arg//\{task\}/$SLURM_ARRAY_TASK_ID}"); done
echo "task $SLURM_ARRAY_TASK_ID of job $SLURM_ARRAY_JOB_ID on $(hostname): ${args[*]}" >&2
exec "${args[@]}"
