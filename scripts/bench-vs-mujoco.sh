#!/usr/bin/env bash
# The project's integrators and MuJoCo's on the standard trial, back to back in one run, each
# against its own converged answer; one work-precision figure of both (BENCHMARKS.md, "Against
# MuJoCo").
#   scripts/bench-vs-mujoco.sh [OUT_DIR]     (default out/bench_vs_mujoco; build first: ./build)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/bench_vs_mujoco}"
mkdir -p "$out"
[[ -x build/bin/bench_vs_mujoco ]] || { echo "bench-vs-mujoco: build/bin/bench_vs_mujoco missing (libmujoco-dev, then build)" >&2; exit 2; }
# CPU time (the thread inside Simulation::step()) is what the figure plots: the machine is shared.
./build/bin/bench_integrators --only cvode,ros34pw2,ros2 --rtols 1e-4,1e-6 --ros-rtols 1e-4,1e-5,1e-6 \
  --ros2-rtols 1e-3,3e-4,1e-4 --articulated --lie-dts 1e-3 --ref-rtol 1e-9 --no-energy --no-baselines \
  --repeat 5 --interleave --json "$out/bruce.json" >"$out/bruce.md"
./build/bin/bench_vs_mujoco --repeat 5 --json "$out/mujoco.json" >"$out/mujoco.md"
python3 scripts/work-precision-svg.py --cpu "$out/bruce.json" "$out/mujoco.json" "$out/work_precision.svg"
cat "$out/bruce.md" "$out/mujoco.md"
echo "bench-vs-mujoco: figure $out/work_precision.svg"
