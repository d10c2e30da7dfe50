#!/usr/bin/env bash
# The project's speed against MuJoCo 2.2.2 on this machine, side by side, for the four tasks.
#
#   bench/compare_with_mujoco.sh FETCH_MJ [STEPS] [REPEATS]
#
# FETCH_MJ: an executable that steps the Gymnasium-Robotics Fetch scenes in MuJoCo 2.2.2 (the
# `fetch_mj` harness, a small C++ tool kept outside this repository, docs/physics.md; it reads the
# scene XMLs from the folder its FETCH_ASSETS variable names): `FETCH_MJ bench TASK STEPS --seed 1`
# (TASK reach, push, pick or slide) must run STEPS env steps of random actions with a reset every
# 50 and print a line `env_steps_per_s N`. For each task and each repeat, interleaved so that both
# see the same machine:
#   1. `fetch_mj bench TASK STEPS`: MuJoCo's env steps/s (random actions, resets every 50 steps)
#      and its whole-process wall time;
#   2. build/bench/task_step_bench for the task, given that MuJoCo figure: the per-step ratio
#      x_mujoco;
#   3. `nsr rollout --policy random` of STEPS / 50 episodes: the whole-process ratio (start-up,
#      scene building and resets included), MuJoCo's wall time over ours.
# Prints one line per task and repeat, and the CPU model. Run it on a quiet machine.
set -euo pipefail

if [[ $# -lt 1 || ! -x "$1" ]]; then
  echo "usage: bench/compare_with_mujoco.sh FETCH_MJ [STEPS=3000] [REPEATS=2] (FETCH_MJ: an executable fetch_mj)" >&2
  exit 2
fi
fetch_mj=$1
steps=${2:-3000}
repeats=${3:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
nsr=$root/build/experiments/nsr
bench=$root/build/bench/task_step_bench
for program in "$nsr" "$bench"; do
  [[ -x $program ]] || { echo "compare_with_mujoco.sh: $program is not built (cmake --build build)" >&2; exit 2; }
done
if [[ ! $steps =~ ^[0-9]+$ ]] || (( steps < 50 || steps % 50 != 0 )); then
  echo "compare_with_mujoco.sh: STEPS must be a positive multiple of 50 (got $steps)" >&2
  exit 2
fi
if [[ ! $repeats =~ ^[1-9][0-9]*$ ]]; then
  echo "compare_with_mujoco.sh: REPEATS must be a positive integer (got $repeats)" >&2
  exit 2
fi

# Wall-clock seconds of a command (its output discarded).
wall_seconds() {
  local start end
  start=$(date +%s.%N)
  "$@" >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN {print b - a}'
}

echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores"
printf '%-18s %6s %12s %12s %9s %14s %14s %9s\n' task repeat mujoco_sps nsr_sps x_step \
  mujoco_wall_s nsr_wall_s x_process
for repeat in $(seq "$repeats"); do
  for task in reach push pick slide; do
    case $task in
      reach) id=FetchReach ;;
      push) id=FetchPush ;;
      pick) id=FetchPickAndPlace ;;
      slide) id=FetchSlide ;;
    esac
    start=$(date +%s.%N)
    mujoco_sps=$("$fetch_mj" bench "$task" "$steps" --seed 1 | awk '/^env_steps_per_s/ {print $2}')
    mujoco_wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
    [[ -n $mujoco_sps ]] || { echo "compare_with_mujoco.sh: no env_steps_per_s from $fetch_mj" >&2; exit 1; }
    line=$(NSR_MUJOCO_STEPS_PER_S="$id=$mujoco_sps" "$bench" --benchmark_filter="BM_TaskStep/$id/" 2>/dev/null | grep BM_TaskStep)
    nsr_sps=$(echo "$line" | sed -n 's/.*env_steps_per_s=\([0-9.]*\)\(k\?\)\/s.*/\1 \2/p' |
      awk '{print ($2 == "k") ? $1 * 1000 : $1}')
    x_step=$(echo "$line" | sed -n 's/.*x_mujoco=\([0-9.]*\)\/s.*/\1/p')
    nsr_wall=$(wall_seconds "$nsr" rollout --env "$id" --policy random --episodes $((steps / 50)))
    printf '%-18s %6d %12.1f %12.1f %9.2f %14.2f %14.2f %9.2f\n' "$id" "$repeat" "$mujoco_sps" \
      "$nsr_sps" "$x_step" "$mujoco_wall" "$nsr_wall" "$(awk -v a="$mujoco_wall" -v b="$nsr_wall" 'BEGIN {print a / b}')"
  done
done
