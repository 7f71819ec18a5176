#!/usr/bin/env bash
# Run a planned campaign with GNU parallel, on local cores or over ssh (docs/campaigns.md):
#   scripts/campaign-parallel.sh DIR [JOBS] [-- extra parallel options, e.g. -S host1,host2]
# The job log (DIR/parallel.joblog) and --resume skip the cases parallel already ran; the runner
# itself skips the cases that finished (whoever ran them), so a re-run resumes either way.
set -euo pipefail
dir=${1:?usage: campaign-parallel.sh DIR [JOBS] [-- parallel options]}
shift
jobs=${1:-$(nproc)}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
n=$(($(wc -l < "$dir/cases.csv") - 1))
bruce=${BRUCE:-bruce}
seq 0 $((n - 1)) | parallel --jobs "$jobs" --joblog "$dir/parallel.joblog" --resume --halt soon,fail=1 "$@" \
  "$bruce" campaign run "$dir" --case {}
"$bruce" campaign collect "$dir"
