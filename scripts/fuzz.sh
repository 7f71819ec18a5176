#!/usr/bin/env bash
# Run every libFuzzer harness (fuzz/) for a fixed budget and fail on any finding (crash, sanitizer
# report, an exception other than InputError, a hang over 10 s, more than 2 GB).
#   scripts/fuzz.sh [SECONDS_PER_HARNESS]      (default 60; FUZZ_SECONDS overrides too)
# Environment: FUZZ_BUILD (default build-fuzz, preset fuzz), FUZZ_NICE (nice level, default 0),
# FUZZ_WORK (corpora and findings, default $FUZZ_BUILD/fuzz-work), FUZZ_ONLY (one harness name),
# FUZZ_CPU=1 (the budget is CPU seconds of the harness process, user + sys, not wall time: on a
# shared machine a wall-time budget gives a harness only its share of the cores; the harness is
# stopped with SIGINT once its CPU time reaches the budget, or after 20x the budget in wall time).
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
  wall="$budget"
  [[ "${FUZZ_CPU:-0}" == 1 ]] && wall=$((budget * 20))
  nice -n "$nice_level" "$build/bin/fuzz_$h" -max_total_time="$wall" -timeout=10 -rss_limit_mb=2048 \
    -max_len=32768 -print_final_stats=1 -artifact_prefix="$work/$h/" \
    "$work/$h/corpus" "$work/$h/seeds" >"$log" 2>&1 &
  pid=$!
  t0=$(date +%s)
  stopped=0
  if [[ "${FUZZ_CPU:-0}" == 1 ]]; then
    tck=$(getconf CLK_TCK)
    while kill -0 "$pid" 2>/dev/null; do
      # fields 14 and 15 of /proc/PID/stat: utime and stime in clock ticks
      ticks=$(awk '{print $14 + $15}' "/proc/$pid/stat" 2>/dev/null || echo 0)
      if ((ticks >= budget * tck)); then
        kill -INT "$pid" 2>/dev/null || true
        stopped=1
        break
      fi
      sleep 2
    done
  fi
  rc=0
  wait "$pid" || rc=$?
  # Stopped on its CPU budget: libFuzzer exits non-zero after "run interrupted"; that is a clean end
  # unless a finding was reported before it.
  if ((stopped == 1 && rc != 0)) && grep -q 'libFuzzer: run interrupted; exiting' "$log" &&
    ! grep -qE '^==[0-9]+==ERROR|^SUMMARY:|runtime error|Test unit written' "$log"; then
    rc=0
  fi
  if ((rc == 0)); then
    summary=$(grep -E '^#[0-9]+.*cov:' "$log" | tail -n 1 || true)
    execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
    echo "fuzz: $h ok after $(($(date +%s) - t0)) s wall: ${summary:-no summary line}; ${execs:-?} executions;" \
      "corpus $(ls "$work/$h/corpus" | wc -l) inputs"
  else
    status=1
    echo "fuzz: $h FOUND A PROBLEM (log: $log):"
    grep -E 'ERROR|SUMMARY|fuzz:|Test unit written|runtime error|==[0-9]+==' "$log" | head -n 20 || tail -n 30 "$log"
  fi
done
exit $status
