#!/usr/bin/env bash
# kill -9 soak: kills `nsr train` and then `nsr sweep` (3 seeds, 2 jobs) with SIGKILL at random
# moments KILLS times each, starts them again after every kill (`nsr train --resume RUN`, or the
# run anew when it was killed before its first checkpoint, as a sweep does; the sweep simply
# again), and compares their final checkpoints and progress.csv with uninterrupted runs of the
# same config: byte for byte except the declared wall-clock fields (progress.csv's time_total_s,
# time_env_s, time_update_s; the checkpoint's three trainer times and its checksum, which covers
# them). Prints a summary; exit status 0 when every kill was survived with identical files.
#
#   scripts/kill_soak.sh [KILLS] [SEED]      # defaults: 10 kills, seed 1
#
# The moments: uniformly random over the expected life of each start: STARTUP_S seconds (0.8;
# the program starting, the run folder created or resumed, progress.csv cut back) plus the
# uninterrupted run's time per cycle times the cycles left after the last checkpoint (whole
# epochs of the rows written), so that kills fall on every phase (cycles, evaluations,
# checkpoints, a sweep starting its next run), not only near the end. Everything is written under
# a fresh folder in /tmp (kept, and named at the end); only processes this script started are
# killed (by their process group, which `setsid` made for them).
set -euo pipefail

kills=${1:-10}
seed=${2:-1}
project=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
nsr=${NSR:-$project/build/experiments/nsr}
startup_s=${STARTUP_S:-0.8}
[[ -x $nsr ]] || { echo "kill_soak: no program at $nsr (build first)" >&2; exit 2; }
work=$(mktemp -d /tmp/nsr_kill_soak.XXXXXX)
# A copy of the program, so that a rebuild meanwhile changes nothing (sweeps run /proc/self/exe).
cp "$nsr" "$work/nsr"
nsr=$work/nsr
RANDOM=$seed

# The config: FetchReach, 2 workers, 6 epochs x 4 cycles, a checkpoint every epoch (~4 s a run).
config=$work/soak.yaml
cat > "$config" <<'EOF'
name: soak
task: FetchReach
workers: 2
epochs: 6
cycles_per_epoch: 4
updates_per_cycle: 4
batch_size: 32
hidden_size: 16
rnd_hidden_size: 8
buffer_size: 3000
evaluation_episodes: 1
evaluate_every_cycle_epochs: 1
checkpoint_every_epochs: 1
EOF
cycles_per_epoch=4
cycles=$((6 * cycles_per_epoch))
seeds=3

# ------------------------------------------------------------------------------------------
# Helpers
# ------------------------------------------------------------------------------------------

# Complete rows of the progress.csv files given (all together; missing files count 0).
rows() {
  local sum=0 file lines
  for file in "$@"; do
    [[ -f $file ]] || continue
    lines=$(wc -l < "$file")
    ((lines > 0)) && sum=$((sum + lines - 1))
  done
  echo "$sum"
}

# Whether process $1 is running (not gone, not a zombie waiting to be reaped).
alive() {
  local state
  state=$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null) || return 1
  [[ -n $state && $state != Z ]]
}

# A random number of seconds in [0, $1) with millisecond steps.
random_seconds() {
  awk -v r="$(( (RANDOM << 15 | RANDOM) % 1000000 ))" -v s="$1" 'BEGIN { printf "%.3f", r / 1000000 * s }'
}

# Waits until a random moment of the expected rest of process $1's life ($2 seconds: its start
# plus the cycles it has left); returns 1 when the process ended before it. Sets `moment`.
wait_for_moment() {
  local pid=$1 delay
  delay=$(random_seconds "$2")
  moment="at ${delay} s of ~$2 s"
  local end_ms=$(( $(date +%s%3N) + 10#${delay/./} ))  # delay has 3 decimals
  while alive "$pid" && (( $(date +%s%3N) < end_ms )); do sleep 0.005; done
  alive "$pid"
}

# The rows of the progress.csv files given that their checkpoints hold, about: whole epochs.
checkpointed_rows() {
  local sum=0 file
  for file in "$@"; do sum=$((sum + $(rows "$file") / cycles_per_epoch * cycles_per_epoch)); done
  echo "$sum"
}

# Seconds ($3, decimal) scaled by $1 / $2, plus the start-up time.
life_seconds() {
  awk -v left="$1" -v total="$2" -v s="$3" -v startup="$startup_s" \
    'BEGIN { printf "%.3f", startup + s * left / total }'
}

# Kills the process group $1 with SIGKILL and waits for it (and its members) to be gone.
kill_group() {
  kill -KILL -- "-$1" 2>/dev/null || true
  wait "$1" 2>/dev/null || true
  for _ in $(seq 500); do
    pgrep -g "$1" > /dev/null || return 0
    sleep 0.01
  done
}

failures=0
# Compares the run $2 with the uninterrupted run $1; prints one line.
compare_runs() {
  local reference=$1 run=$2 problems=()
  [[ -f $run/finished ]] || problems+=("not finished")
  # progress.csv: complete rows only, identical without the 3 wall-clock columns.
  if [[ -n $(tail -c 1 "$run/progress.csv") ]]; then problems+=("progress.csv: a torn last row"); fi
  if ! cmp -s <(cut -d, -f1-11 "$reference/progress.csv") <(cut -d, -f1-11 "$run/progress.csv"); then
    problems+=("progress.csv differs")
  fi
  local cycles_seen
  cycles_seen=$(tail -n +2 "$run/progress.csv" | cut -d, -f2 | tr '\n' ' ')
  [[ $cycles_seen == "$(seq -s ' ' 0 $((cycles - 1))) " ]] || problems+=("cycles: $cycles_seen")
  # checkpoint.ckpt: the same size, bytes differing only in the wall-clock fields and checksum.
  local a=$reference/checkpoint.ckpt b=$run/checkpoint.ckpt
  local size fingerprint payload
  size=$(stat -c %s "$a")
  if [[ $size != "$(stat -c %s "$b")" ]]; then
    problems+=("checkpoint sizes differ")
  else
    fingerprint=$(od -An -t u8 -j 12 -N 8 "$a" | tr -d ' ')
    payload=$((12 + 8 + fingerprint + 8))  # 0-based offset of the trainer's record
    # cmp -l: 1-based offsets. Allowed: the times at payload+36..+59, the checksum (last 8).
    local outside
    outside=$( (cmp -l "$a" "$b" || true) | awk -v lo=$((payload + 37)) -v hi=$((payload + 60)) \
      -v tail=$((size - 7)) '!(($1 >= lo && $1 <= hi) || $1 >= tail) { n++ } END { print n + 0 }' )
    ((outside == 0)) || problems+=("checkpoint: $outside bytes differ outside the wall-clock fields")
  fi
  # No stray files (temporaries of killed writes), none missing.
  local listing_a listing_b
  listing_a=$(cd "$reference" && find . -type f ! -path './tensorboard/*' ! -name train.log ! -name sweep.log | sort)
  listing_b=$(cd "$run" && find . -type f ! -path './tensorboard/*' ! -name train.log ! -name sweep.log | sort)
  [[ $listing_a == "$listing_b" ]] ||
    problems+=("files differ: $(diff <(echo "$listing_a") <(echo "$listing_b") | grep '^[<>]' | tr '\n' ' ' || true)")
  if ((${#problems[@]} == 0)); then
    echo "  identical: $run"
  else
    echo "  DIFFERENT: $run: ${problems[*]}"
    failures=$((failures + 1))
  fi
}

# ------------------------------------------------------------------------------------------
# nsr train
# ------------------------------------------------------------------------------------------

echo "kill_soak: $kills kills each, seed $seed, in $work"
start_s=$(date +%s)
reference_start_ms=$(date +%s%3N)
"$nsr" train "$config" "runs_dir=$work/reference" --quiet
train_s=$(awk -v ms=$(( $(date +%s%3N) - reference_start_ms )) 'BEGIN { printf "%.3f", ms / 1000 }')
folder=$work/killed/soak/seed0
train_kills=0 restarts=0 resumes=0
while true; do
  if [[ -f $folder/checkpoint.ckpt ]]; then
    resumes=$((resumes + 1))
    setsid "$nsr" train --resume "$folder" --quiet >> "$work/train.out" 2>&1 &
  else
    [[ -d $folder ]] && restarts=$((restarts + 1))  # killed before its first checkpoint
    rm -rf "$folder"
    setsid "$nsr" train "$config" "runs_dir=$work/killed" --quiet >> "$work/train.out" 2>&1 &
  fi
  pid=$!
  life=$(life_seconds $((cycles - $(checkpointed_rows "$folder/progress.csv"))) "$cycles" "$train_s")
  if ((train_kills < kills)) && wait_for_moment "$pid" "$life"; then
    kill_group "$pid"
    train_kills=$((train_kills + 1))
    echo "  train kill $train_kills: $moment ($(rows "$folder/progress.csv") rows)"
  else
    status=0
    wait "$pid" || status=$?
    ((status == 0)) || { echo "kill_soak: nsr train failed ($status), see $work/train.out" >&2; exit 1; }
    ((train_kills >= kills)) && break
    # Finished before the moment: start the next round on a fresh run.
    echo "  (the run finished before kill $((train_kills + 1)); comparing, then again)"
    compare_runs "$work/reference/soak/seed0" "$folder"
    rm -rf "$work/killed"
  fi
done
echo "train: $train_kills kills, $resumes resumes from a checkpoint, $restarts restarts of a run killed before its first checkpoint"
compare_runs "$work/reference/soak/seed0" "$folder"

# ------------------------------------------------------------------------------------------
# nsr sweep (3 seeds, 2 at a time)
# ------------------------------------------------------------------------------------------

sweep=(sweep "$config" --seeds 0-$((seeds - 1)) --jobs 2)
reference_start_ms=$(date +%s%3N)
"$nsr" "${sweep[@]}" "runs_dir=$work/sweep-reference" > "$work/sweep-reference.out" 2>&1
sweep_s=$(awk -v ms=$(( $(date +%s%3N) - reference_start_ms )) 'BEGIN { printf "%.3f", ms / 1000 }')
progress_files=()
for ((s = 0; s < seeds; ++s)); do progress_files+=("$work/sweep-killed/soak/seed$s/progress.csv"); done
sweep_kills=0
while true; do
  setsid "$nsr" "${sweep[@]}" "runs_dir=$work/sweep-killed" >> "$work/sweep.out" 2>&1 &
  pid=$!
  life=$(life_seconds $((seeds * cycles - $(checkpointed_rows "${progress_files[@]}"))) \
    $((seeds * cycles)) "$sweep_s")
  if ((sweep_kills < kills)) && wait_for_moment "$pid" "$life"; then
    kill_group "$pid"
    sweep_kills=$((sweep_kills + 1))
    echo "  sweep kill $sweep_kills: $moment ($(rows "${progress_files[@]}") rows in all)"
  else
    status=0
    wait "$pid" || status=$?
    ((status == 0)) || { echo "kill_soak: nsr sweep failed ($status), see $work/sweep.out" >&2; exit 1; }
    ((sweep_kills >= kills)) && break
    echo "  (the sweep finished before kill $((sweep_kills + 1)); comparing, then again)"
    for ((s = 0; s < seeds; ++s)); do
      compare_runs "$work/sweep-reference/soak/seed$s" "$work/sweep-killed/soak/seed$s"
    done
    rm -rf "$work/sweep-killed"
  fi
done
echo "sweep: $sweep_kills kills of the sweep and its runs"
for ((s = 0; s < seeds; ++s)); do
  compare_runs "$work/sweep-reference/soak/seed$s" "$work/sweep-killed/soak/seed$s"
done

echo "(uninterrupted: train $train_s s, sweep $sweep_s s)"
echo "kill_soak: $train_kills train kills, $sweep_kills sweep kills, $failures runs different," \
  "$(($(date +%s) - start_s)) s; files in $work"
((failures == 0))
