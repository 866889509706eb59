#!/usr/bin/env bash
# The merge of an actseq job array (submit.sh), once every task succeeded: runs the command given.
set -euo pipefail
echo "merge of job $SLURM_JOB_ID on $(hostname): $*" >&2
exec "$@"
