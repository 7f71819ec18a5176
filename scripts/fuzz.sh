#!/usr/bin/env bash
# Run every libFuzzer harness (fuzz/) for a fixed budget and fail on any finding (crash, sanitizer
# report, an exception other than InputError, a hang over 10 s, more than 2 GB).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS]      (default 60; FUZZ_SECONDS overrides too)
# Environment: FUZZ_BUILD (default build-fuzz, preset fuzz), FUZZ_NICE (nice level, default 0),
# FUZZ_WORK (corpora and findings, default $FUZZ_BUILD/fuzz-work), FUZZ_ONLY (one harness name).
# Seeds: the committed fuzz/corpus/<harness>/ files plus seeds made here from data/ (the bundled
# URDF, plant.yaml, configs and the first rows of the bundled logs). The corpus grown in FUZZ_WORK is
# kept between runs. A finding is saved as $FUZZ_WORK/<harness>/crash-* (or timeout-*, oom-*): add
# it to tests/data/fuzz/ and a regression case to tests/test_fuzz_regressions.cpp.
set -euo pipefail
cd "$(dirname "$0")/.."
budget="${1:-${FUZZ_SECONDS:-60}}"
build="${FUZZ_BUILD:-build-fuzz}"
work="${FUZZ_WORK:-$build/fuzz-work}"
nice_level="${FUZZ_NICE:-0}"

if [[ ! -x "$build/bin/fuzz_log_csv" ]]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j2
fi

seed() {  # seed HARNESS NAME < content
  mkdir -p "$work/$1/seeds"
  cat >"$work/$1/seeds/$2"
}
for h in log_csv plant_yaml config_yaml compensation urdf_plant; do
  mkdir -p "$work/$h/corpus" "$work/$h/seeds"
  cp fuzz/corpus/$h/* "$work/$h/seeds/" 2>/dev/null || true
done
for f in data/logs/*.csv; do
  head -n 40 "$f" | seed log_csv "$(basename "$f")"
done
for f in data/bruce/plant.yaml data/logs/*.truth.yaml; do seed plant_yaml "$(basename "$f")" <"$f"; done
for f in data/configs/*.yaml; do seed config_yaml "$(basename "$f")" <"$f"; done
seed urdf_plant bruce.urdf <data/bruce/bruce.urdf

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export BRUCE_FUZZ_PLANT="$PWD/data/bruce/plant.yaml"
status=0
for h in log_csv plant_yaml config_yaml compensation urdf_plant; do
  [[ -n "${FUZZ_ONLY:-}" && "$FUZZ_ONLY" != "$h" ]] && continue
  log="$work/$h/fuzz.log"
  echo "fuzz: $h for ${budget} s"
  # max_len: the bundled URDF (14 kB) is the largest seed; room for growth above it.
  if nice -n "$nice_level" "$build/bin/fuzz_$h" -max_total_time="$budget" -timeout=10 -rss_limit_mb=2048 \
    -max_len=32768 -print_final_stats=1 -artifact_prefix="$work/$h/" \
    "$work/$h/corpus" "$work/$h/seeds" >"$log" 2>&1; then
    summary=$(grep -E '^#[0-9]+.*(DONE|pulse)' "$log" | tail -n 1 || true)
    echo "fuzz: $h ok: ${summary:-no summary line}; corpus $(ls "$work/$h/corpus" | wc -l) inputs"
  else
    status=1
    echo "fuzz: $h FOUND A PROBLEM (log: $log):"
    grep -E 'ERROR|SUMMARY|fuzz:|Test unit written|runtime error|==[0-9]+==' "$log" | head -n 20 || tail -n 30 "$log"
  fi
done
exit $status
