#!/bin/bash
# The table of a campaign once its array finished: submitted by scripts/campaign-submit.sh with
# --dependency=afterok:<array job>, so it runs only when every task succeeded.
#SBATCH --job-name=bruce-campaign-collect
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
dir=${1:?usage: sbatch --dependency=afterok:JOB campaign-collect.sbatch DIR}
exec "${BRUCE:-bruce}" campaign collect "$dir"
