#!/bin/bash
# One case of a planned campaign per array task (docs/campaigns.md). Submit with
# scripts/campaign-submit.sh, or by hand:
#   sbatch --array=0-$((N-1))%T scripts/campaign-array.sbatch DIR
# (N cases from `bruce campaign plan`, at most T running at once). Each task runs case
# SLURM_ARRAY_TASK_ID (+ CAMPAIGN_OFFSET, for campaigns longer than MaxArraySize) into
# DIR/cases/<folder>, atomically; a task whose case finished before exits 0 at once, so
# re-submitting the whole array resumes it. A robot that fell is a result (exit 0); bad input
# (exit 2) or a crash (exit 3) fails the task, and an afterok collect job then does not run.
#SBATCH --job-name=bruce-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
dir=${1:?usage: sbatch --array=0-N%T campaign-array.sbatch DIR}
exec "${BRUCE:-bruce}" campaign run "$dir" --offset "${CAMPAIGN_OFFSET:-0}"
