#!/usr/bin/env bash
# Throughput of the campaign runner (BENCHMARKS.md, "Campaign throughput"):
#   1. cases per minute with `bruce campaign run DIR --local -j 1` and `-j 2` (fresh plans);
#   2. the per-case overhead of the array path: every case run one at a time as a Slurm task runs
#      it (`bruce campaign run DIR --case N`: plan read, child process, staging, rename, case.json)
#      against the same command line run plainly (`bruce push ... --out D`), interleaved so drifts
#      of the machine's load hit both alike.
#   bench/campaign_throughput.sh [BRUCE] [CASES]     (default build/bin/bruce, 24 cases)
# Run from the repository root (the cases' default config path is relative). Prints Markdown.
set -euo pipefail
bruce=$(realpath "${1:-build/bin/bruce}")
cases=${2:-24}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/bench.yaml" <<EOF
name: throughput
command: push
options: {settle: 1, pre: 0.2, window: 1.0, controller: cic}
axes:
  impulse: {from: 0.1, to: 0.6, count: $cases, unit: N s}
EOF
now() { date +%s.%N; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "- version: $("$bruce" --version)"
echo "- machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "- date: $(date -u +%Y-%m-%dT%H:%M:%SZ); load average at start: $(load)"
echo "- campaign: $cases push cases (controller cic, settle 1 s, window 1 s, impulses 0.1 .. 0.6 N s)"
echo
declare -A rate
for j in 1 2; do
  "$bruce" campaign plan "$work/bench.yaml" --out "$work/j$j" > /dev/null
  t0=$(now)
  "$bruce" campaign run "$work/j$j" --local -j "$j" > /dev/null
  t1=$(now)
  rate[$j]=$(echo "$cases * 60 / ($t1 - $t0)" | bc -l)
  printf -- "- --local -j %d: %d cases in %.1f s = %.1f cases/min (load after: %s)\n" "$j" "$cases" \
    "$(echo "$t1 - $t0" | bc -l)" "${rate[$j]}" "$(load)"
done
printf -- "- speed-up -j 2 / -j 1: **%.2fx**\n" "$(echo "${rate[2]} / ${rate[1]}" | bc -l)"
# The array path against plain runs, one case at a time, alternating which goes first.
"$bruce" campaign plan "$work/bench.yaml" --out "$work/array" > /dev/null
plain=0
array=0
for ((k = 0; k < cases; k++)); do
  args=$(python3 -c "import json,sys; p=json.load(open('$work/array/plan.json')); print(' '.join(p['cases'][$k]['args']))")
  run_plain() {
    local t0 t1
    t0=$(now)
    # shellcheck disable=SC2086
    "$bruce" $args --out "$work/plain$k" > /dev/null || true  # exit 1 (fell) is a result
    t1=$(now)
    plain=$(echo "$plain + $t1 - $t0" | bc -l)
  }
  run_array() {
    local t0 t1
    t0=$(now)
    "$bruce" campaign run "$work/array" --case "$k" > /dev/null
    t1=$(now)
    array=$(echo "$array + $t1 - $t0" | bc -l)
  }
  if ((k % 2)); then run_plain; run_array; else run_array; run_plain; fi
done
printf -- "- plain runs: %.2f s per case; array path (campaign run --case N): %.2f s per case\n" \
  "$(echo "$plain / $cases" | bc -l)" "$(echo "$array / $cases" | bc -l)"
printf -- "- overhead of the array path: **%+.1f %%** (load at end: %s)\n" \
  "$(echo "100 * ($array - $plain) / $plain" | bc -l)" "$(load)"
