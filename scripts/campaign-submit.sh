#!/usr/bin/env bash
# Submit a planned campaign to Slurm: one array (at most THROTTLE tasks at once, the `%` of
# --array) and a collect job that waits for it (--dependency=afterok). Prints the two job ids.
#   scripts/campaign-submit.sh DIR [THROTTLE] [-- extra sbatch options]
# BRUCE names the bruce binary (default: bruce on PATH); it is passed to the jobs. Relative paths in
# the campaign's options are taken from the directory you submit from (the jobs' working directory).
set -euo pipefail
dir=${1:?usage: campaign-submit.sh DIR [THROTTLE] [-- sbatch options]}
shift
throttle=${1:-8}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
n=$(($(wc -l < "$dir/cases.csv") - 1))
[ "$n" -gt 0 ] || { echo "campaign-submit: $dir/cases.csv lists no case (run bruce campaign plan)" >&2; exit 2; }
export BRUCE=${BRUCE:-bruce}
array=$(sbatch --parsable --export=ALL --array="0-$((n - 1))%$throttle" -o "$dir/slurm-case-%A_%a.out" "$@" \
  "$here/campaign-array.sbatch" "$dir")
array=${array%%;*}
collect=$(sbatch --parsable --export=ALL --dependency="afterok:$array" -o "$dir/slurm-collect-%j.out" "$@" \
  "$here/campaign-collect.sbatch" "$dir")
collect=${collect%%;*}
echo "$array $collect"
