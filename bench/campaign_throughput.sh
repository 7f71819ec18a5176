#!/usr/bin/env bash
# Throughput and fixed cost of the campaign runner (BENCHMARKS.md, "Campaign throughput"):
#   bench/campaign_throughput.sh [BRUCE] [CASES] [ROUNDS]   (default build/bin/bruce, 24 cases, 5 rounds)
# Run from the repository root. bench/campaign_throughput.py does the work (interleaved rounds,
# medians and spreads, the fixed costs alone); this keeps the documented command line.
set -euo pipefail
exec python3 "$(dirname "$0")/campaign_throughput.py" --bruce "${1:-build/bin/bruce}" --cases "${2:-24}" \
  --rounds "${3:-5}"
