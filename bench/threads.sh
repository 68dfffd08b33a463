#!/usr/bin/env bash
# 1 -> 2 threads from a run's own checkpoint: times a short window of the run that wrote the
# checkpoint (its scenario is read from the checkpoint itself), alternating
#   1 thread on CPU 0, 1 thread on CPU 1, 2 threads (OpenMP default wait), 2 threads passive,
# REPS times, and prints the median loop wall time of each. Pinning one thread to each CPU in
# turn shows whether the machine's CPUs run the same work equally fast (a static, deterministic
# split of the work between threads is paced by the slower one).
# Usage: bench/threads.sh CHECKPOINT [window_s] [reps]   (ICEDRILL=path to override)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
ck=${1:?usage: bench/threads.sh CHECKPOINT [window_s] [reps]}
window=${2:-0.02}
reps=${3:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$here/../scripts/checkpoint-scenario.py" "$ck" "$work/scenario.json"
t0=$("$ICEDRILL" simulate -s "$work/scenario.json" -o "$work/probe.h5" --restart "$ck" --stop-time 0 --json 2>/dev/null |
     python3 -c "import json,sys; print(json.load(sys.stdin)['simulated_time_s'])")
stop=$(python3 -c "print($t0 + $window)")
declare -A times
configs=("1 cpu0" "1 cpu1" "2 default" "2 passive")
for r in $(seq "$reps"); do
  for cfg in "${configs[@]}"; do
    read -r th how <<< "$cfg"
    pre=(); envs=()
    case $how in
      cpu0) pre=(taskset -c 0) ;;
      cpu1) pre=(taskset -c 1) ;;
      passive) envs=(OMP_WAIT_POLICY=passive) ;;
    esac
    t=$(env "${envs[@]}" "${pre[@]}" "$ICEDRILL" simulate -s "$work/scenario.json" -o "$work/w.h5" \
          --restart "$ck" --stop-time "$stop" --threads "$th" --json 2>/dev/null |
        python3 -c "import json,sys; print(json.load(sys.stdin)['loop_time_s'])")
    echo "rep $r: $th thread(s) $how: loop wall $t s"
    times[$cfg]="${times[$cfg]:-} $t"
  done
done
med() { python3 -c "import statistics,sys; print(f'{statistics.median(map(float, sys.argv[1:])):.3f}')" $1; }
m10=$(med "${times[1 cpu0]}"); m11=$(med "${times[1 cpu1]}")
m2=$(med "${times[2 default]}"); m2p=$(med "${times[2 passive]}")
echo "window ${window} s from t = ${t0} s, medians of ${reps}:"
python3 - "$m10" "$m11" "$m2" "$m2p" <<'PY'
import sys
c0, c1, d, p = map(float, sys.argv[1:])
fast = min(c0, c1)
print(f"1 thread cpu0={c0:.3f} s cpu1={c1:.3f} s (slower/faster {max(c0, c1) / fast:.2f}); "
      f"2 threads default={d:.3f} s passive={p:.3f} s")
print(f"speedup_vs_faster_cpu={fast / d:.2f} speedup_vs_slower_cpu={max(c0, c1) / d:.2f} "
      f"passive_cost={p / d:.2f}")
PY
