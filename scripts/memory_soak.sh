#!/usr/bin/env bash
# Memory over a long run: runs `nsr train` on a paper-protocol config with a shortened replay
# buffer, samples its resident memory every few seconds, and reports whether it stays flat once
# the buffers are full.
#
#   scripts/memory_soak.sh [MINUTES] [KEY=VALUE ...]
#
# MINUTES (default 60) is how long training runs before it is stopped with SIGINT (it finishes
# the cycle, checkpoints and exits 130). KEY=VALUE are config overrides after the soak's own
# (buffer_size=2500: 50 episodes per worker, full after 50 cycles; a later buffer_size wins).
# Environment:
#   NSR       the program (default: build/experiments/nsr of this checkout; copy it elsewhere
#             first if build/ may be rebuilt during the soak)
#   CONFIG    the experiment (default experiments/paper/fig3/push_nsr.yaml, the paper protocol;
#             the `paper` profile adds no keys but its seed count)
#   SOAK_DIR  where the run folder, the CSV and the logs go (default: a new /tmp/nsr-memsoak.*);
#             never inside the checkout or ~/nsr-campaign
#   INTERVAL  seconds between samples (default 5)
#   NICE      niceness of the training run (default 10)
# Output: $SOAK_DIR/memory.csv, one row per sample:
#   time_s, cycle (rows of progress.csv), rss_mib, hwm_mib (VmRSS, VmHWM), rss_anon_mib,
#   rss_file_mib, vm_size_mib, threads, checkpoint_mib, progress_kib, tensorboard_kib
# and a summary (also in $SOAK_DIR/summary.txt): RSS at the start, at buffer-full and at the
# end, the least-squares slope of RSS after the fill (MiB per hour), and the projection of the
# buffer's memory to the paper's full buffer.
set -euo pipefail

project="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
minutes="${1:-60}"
[[ $# -gt 0 ]] && shift
[[ "$minutes" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "memory_soak: MINUTES must be a number, got '$minutes'" >&2; exit 2; }
nsr="${NSR:-$project/build/experiments/nsr}"
config="${CONFIG:-$project/experiments/paper/fig3/push_nsr.yaml}"
interval="${INTERVAL:-5}"
niceness="${NICE:-10}"
[[ -x "$nsr" ]] || { echo "memory_soak: no program at $nsr (build first, or set NSR)" >&2; exit 1; }

# --- The soak's folder: outside the checkout and the campaign's runs.
soak_dir="$(realpath -m "${SOAK_DIR:-$(mktemp -d /tmp/nsr-memsoak.XXXXXX)}")"
campaign_dir="$(realpath -m ~/nsr-campaign)"
case "$soak_dir/" in
  "$(realpath "$project")"/* | "$campaign_dir"/*)
    echo "memory_soak: SOAK_DIR must be outside $project and $campaign_dir" >&2; exit 2 ;;
esac
mkdir -p "$soak_dir"
csv="$soak_dir/memory.csv"
run_dir="$soak_dir/runs/memory_soak/seed0"
[[ -e "$run_dir" ]] && { echo "memory_soak: $run_dir exists; use a new SOAK_DIR" >&2; exit 2; }

# --- Start training in the background (its own output to train.out).
nice -n "$niceness" "$nsr" train "$config" runs_dir="$soak_dir/runs" name=memory_soak seed=0 \
  buffer_size=2500 "$@" >"$soak_dir/train.out" 2>&1 &
pid=$!
echo "$pid" >"$soak_dir/train.pid"
# A signal to this script stops the run too (it checkpoints and exits).
trap 'kill -INT "$pid" 2>/dev/null || true' INT TERM
echo "memory_soak: nsr train pid $pid, folder $soak_dir, $minutes min, a sample every $interval s"

# --- Sampling: /proc/<pid>/status and the run folder's files.
kib_of() { awk -v k="$1:" '$1 == k { print $2; exit }' "/proc/$pid/status" 2>/dev/null || true; }
file_kib() { if [[ -e "$1" ]]; then du -sk "$1" 2>/dev/null | awk '{ print $1 }'; else echo 0; fi; }
start=$(date +%s.%N)
echo "time_s,cycle,rss_mib,hwm_mib,rss_anon_mib,rss_file_mib,vm_size_mib,threads,checkpoint_mib,progress_kib,tensorboard_kib" >"$csv"
sample() {
  local rss hwm anon file size threads rows now
  rss=$(kib_of VmRSS); [[ -n "$rss" ]] || return 1
  hwm=$(kib_of VmHWM); anon=$(kib_of RssAnon); file=$(kib_of RssFile)
  size=$(kib_of VmSize); threads=$(kib_of Threads)
  rows=0
  [[ -f "$run_dir/progress.csv" ]] && rows=$(($(wc -l <"$run_dir/progress.csv") - 1))
  ((rows < 0)) && rows=0
  now=$(date +%s.%N)
  awk -v t="$(echo "$now - $start" | bc)" -v c="$rows" -v r="$rss" -v h="$hwm" -v a="$anon" \
      -v f="$file" -v s="$size" -v n="$threads" -v ck="$(file_kib "$run_dir/checkpoint.ckpt")" \
      -v p="$(file_kib "$run_dir/progress.csv")" -v tb="$(file_kib "$run_dir/tensorboard")" \
      'BEGIN { printf "%.1f,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%.2f,%d,%d\n",
               t, c, r/1024, h/1024, a/1024, f/1024, s/1024, n, ck/1024, p, tb }' >>"$csv"
}
deadline=$(echo "$start + $minutes * 60" | bc)
while kill -0 "$pid" 2>/dev/null && (($(echo "$(date +%s.%N) < $deadline" | bc))); do
  sample || break
  sleep "$interval"
done

# --- Stop: SIGINT checkpoints and stops after the current cycle; keep sampling until it exits.
if kill -0 "$pid" 2>/dev/null; then
  sample || true
  kill -INT "$pid" 2>/dev/null || true
  while kill -0 "$pid" 2>/dev/null; do sample || break; sleep 1; done
fi
status=0
wait "$pid" || status=$?
echo "memory_soak: nsr train exited with status $status (130: stopped by SIGINT)"

# --- The buffer's sizes from the resolved config (sizes of sim/fetch_env.cpp: T = 50 steps,
#     3 goal and 4 action floats, 25 observation floats, 10 for FetchReach).
key() { awk -v k="$1:" '$1 == k { print $2; exit }' "$run_dir/config.yaml" | tr -d '"'; }
task=$(key task); workers=$(key workers); rollouts=$(key rollouts_per_worker)
buffer=$(key buffer_size); epochs=$(key epochs); cycles_per_epoch=$(key cycles_per_epoch)
steps=50; goal=3; action=4; observation=25
[[ "$task" == FetchReach* ]] && observation=10
floats=$(((steps + 1) * (observation + goal) + goal + steps * action))   # per stored episode
capacity=$((buffer / steps))                                           # episodes per worker
paper_capacity=$((700000 / steps))
fill_cycle=$(((capacity + rollouts - 1) / rollouts))                   # cycles to fill it
run_cycles=$((epochs * cycles_per_epoch))

# --- The summary: RSS at start, at fill, at the end, and the post-fill slope (least squares).
{
  echo "config: $config + runs_dir name seed buffer_size=2500 $*"
  echo "task $task, $workers workers x $rollouts rollouts, buffer_size $buffer transitions = $capacity episodes per worker, full after cycle $fill_cycle"
  awk -F, -v fill="$fill_cycle" -v cap="$capacity" -v w="$workers" -v fl="$floats" \
      -v pcap="$paper_capacity" -v rc="$run_cycles" -v ro="$rollouts" '
    NR == 1 { next }
    { n++; t[n] = $1; c[n] = $2; r[n] = $3; h[n] = $4 }
    END {
      if (n == 0) { print "no samples"; exit 1 }
      for (i = 1; i <= n && c[i] < 1; i++) {}
      if (i <= n) printf "RSS at the first cycle (t = %.0f s, cycle %d): %.1f MiB\n", t[i], c[i], r[i]
      for (f = 1; f <= n && c[f] < fill; f++) {}
      # Before the fill: RSS per cycle (least squares over cycles 1 .. fill - 1), the pages the
      # stored episodes touch (the buffers are allocated up front, resident as they are written).
      m = 0; sc = sr = scc = scr = 0
      for (j = i; j < f; j++) { m++; sc += c[j]; sr += r[j]; scc += c[j] * c[j]; scr += c[j] * r[j] }
      if (m > 1 && m * scc - sc * sc > 0)
        printf "before the fill: RSS grows %.1f KiB per cycle (the stored episodes: %d workers x %d rollouts x %d floats x 4 B = %.1f KiB)\n",
               1024 * (m * scr - sc * sr) / (m * scc - sc * sc), w, ro, fl, w * ro * fl * 4 / 1024
      if (f > n) { printf "the buffer did not fill (last cycle %d < %d)\n", c[n], fill; exit 0 }
      printf "RSS at buffer full (t = %.0f s, cycle %d): %.1f MiB\n", t[f], c[f], r[f]
      printf "RSS at the end (t = %.0f s, cycle %d): %.1f MiB; peak (VmHWM) %.1f MiB\n", t[n], c[n], r[n], h[n]
      # Least-squares slope of RSS against time over the samples from the fill on.
      m = 0; st = sr = stt = str = 0; lo = hi = r[f]
      for (i = f; i <= n; i++) {
        x = t[i] / 3600; m++; st += x; sr += r[i]; stt += x * x; str += x * r[i]
        if (r[i] < lo) lo = r[i]; if (r[i] > hi) hi = r[i]
      }
      d = m * stt - st * st
      if (m > 1 && d > 0) {
        slope = (m * str - st * sr) / d
        printf "after the fill: %d samples over %.1f min and %d cycles, RSS %.1f .. %.1f MiB, slope %.2f MiB/h (%.3f MiB per 100 cycles)\n",
               m, (t[n] - t[f]) / 60, c[n] - c[f], lo, hi, slope,
               (c[n] > c[f]) ? slope * (t[n] - t[f]) / 3600 / (c[n] - c[f]) * 100 : 0
      }
      # What the buffers hold: preallocated, resident as episodes are stored.
      mib = 1024 * 1024
      printf "buffers here: %d workers x %d episodes x %d floats x 4 B = %.2f MiB\n", w, cap, fl, w * cap * fl * 4 / mib
      printf "buffers of the paper (buffer_size 700000): %d workers x %d episodes x %d floats x 4 B = %.1f MiB when full\n", w, pcap, fl, w * pcap * fl * 4 / mib
      held = rc * ro; if (held > pcap) held = pcap
      printf "a paper run of %d cycles stores %d episodes per worker: %.1f MiB of them resident at its end (%.0f %% of the capacity)\n",
             rc, held, w * held * fl * 4 / mib, 100 * held / pcap
    }' "$csv"
  echo "samples: $csv"
} | tee "$soak_dir/summary.txt"
