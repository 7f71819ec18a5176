#!/usr/bin/env bash
# The robot-sensing loop's cost against the oracle loop, end to end (issue 11): `bruce simulate`
# (stand_push.yaml: 1 s settling, then the default push) for each integrator, controller and
# sensing, interleaved over ROUNDS rounds; process CPU time (user + system, /usr/bin/time) and the
# integrator's steps and right-hand sides from summary.json. Prints one CSV row per run, then the
# minimum CPU over the rounds and the robot / oracle ratio per integrator and controller.
# Usage (from the source folder): bench/sensing_ratio.sh [BRUCE] [DURATION] [ROUNDS] [OUT]
#   defaults: build/bin/bruce, 10 s, 2 rounds, /tmp/sensing_ratio
# Integrators at the tolerances of BENCHMARKS.md's issue-18 rows: ROS34PW2 1e-4, ROS2 1e-3, CVODE 1e-4.
set -euo pipefail
BRUCE=${1:-build/bin/bruce}
DURATION=${2:-10}
ROUNDS=${3:-2}
OUT=${4:-/tmp/sensing_ratio}
mkdir -p "$OUT"
CSV="$OUT/runs.csv"
echo "round,integrator,rtol,controller,sensing,cpu_s,wall_s,steps,rhs" > "$CSV"
for r in $(seq 1 "$ROUNDS"); do
  for ir in ros34pw2:1e-4 ros2:1e-3 cvode:1e-4; do
    i=${ir%%:*}; tol=${ir##*:}
    for c in pd qp cic; do
      for s in oracle robot; do
        d="$OUT/$i-$c-$s"
        /usr/bin/time -f "%U %S %e" -o "$OUT/time.txt" "$BRUCE" simulate --controller "$c" --integrator "$i" \
          --rtol "$tol" --sensing "$s" --duration "$DURATION" -o "$d" --overwrite > /dev/null 2>&1 || true
        read -r u sy w < "$OUT/time.txt"
        counts=$(python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['counters']; print(c['steps'], c['rhs_evals'])" "$d/summary.json")
        read -r st rh <<< "$counts"
        cpu=$(python3 -c "print(f'{$u + $sy:.3f}')")
        echo "$r,$i,$tol,$c,$s,$cpu,$w,$st,$rh" | tee -a "$CSV"
      done
    done
  done
done
python3 - "$CSV" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
best = {}
for r in rows:
    k = (r["integrator"], r["controller"], r["sensing"])
    best[k] = min(best.get(k, 1e99), float(r["cpu_s"]))
    best[k + ("steps",)] = r["steps"]
print("integrator,controller,oracle_cpu_s,robot_cpu_s,ratio,steps_oracle,steps_robot")
for i in ("ros34pw2", "ros2", "cvode"):
    for c in ("pd", "qp", "cic"):
        o, rb = best.get((i, c, "oracle")), best.get((i, c, "robot"))
        if o and rb:
            print(f"{i},{c},{o:.3f},{rb:.3f},{rb / o:.3f},{best[(i, c, 'oracle', 'steps')]},{best[(i, c, 'robot', 'steps')]}")
PY
