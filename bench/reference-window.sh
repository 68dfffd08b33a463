#!/usr/bin/env bash
# Projects the wall time of the reference scenario (examples/paper/reference.json, 80 s of
# drilling) from a window at its final depth, the slowest part of the run (the most
# particles in motion, the most drill contacts). The auger is first driven quickly to the
# final depth (6,000 mm/min, same rotation), a checkpoint is written there, and then the
# nominal drilling (200 rpm, 40 mm/min) is timed over a window from that checkpoint:
#   projected 80 s wall time = window wall time x 80 s / window length.
# Usage: bench/reference-window.sh [work-folder] [threads] [window_s] [freeze:0|1]
# (ICEDRILL=path/to/icedrill to override). Prints the projection as its last line.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
work=${1:-${TMPDIR:-/tmp}/icedrill-reference-window}
threads=${2:-2}
window=${3:-0.05}
freeze=${4:-0}
mkdir -p "$work"
cd "$work"
python3 - "$here/../examples/paper/reference.json" "$window" "$freeze" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
window, freeze = float(sys.argv[2]), sys.argv[3] == "1"
depth_mm = 40.0 * 80.0 / 60.0                     # the reference run's final depth
fast = 6000.0                                     # mm/min for the approach
# The approach is only a way to put the auger at depth: at 12,000 mm/min it threw a particle
# out at 6.2 m/s, above the runaway guard of 5 m/s. The guard is raised for this run (window
# included: a particle still flying from the approach is part of the state the window starts
# from, and the window only measures time).
d.setdefault("solver", {})["max_speed_m_s"] = 20.0
d["protocol"]["phases"] = [
    {"type": "drill", "duration_s": depth_mm / fast * 60.0, "feed_mm_per_min": fast},
    {"type": "drill", "duration_s": window},
]
d["bed"]["freeze"]["enabled"] = freeze
d["output"] = {"series_interval_s": 0.01, "snapshot_interval_s": 0, "xdmf": False}
d.pop("heat", None)
json.dump(d, open("window.json", "w"), indent=1)
print(f"approach {depth_mm / fast * 60.0:.4f} s at {fast} mm/min, window {window} s, "
      f"freeze {'on' if freeze else 'off'}")
PY
t_in=$(python3 -c "print(40.0*80.0/60.0/6000.0*60.0)")
"$ICEDRILL" simulate -s window.json -o approach.h5 --threads "$threads" --stop-time "$t_in" \
  --checkpoint-at "$t_in" --json > approach.json
"$ICEDRILL" simulate -s window.json -o window.h5 --threads "$threads" \
  --restart approach.h5.checkpoint --json > window-run.json
python3 - "$window" "$threads" <<'PY'
import json, sys
w = json.load(open("window-run.json"))
window, threads = float(sys.argv[1]), int(sys.argv[2])
proj = w["loop_time_s"] * 80.0 / window
print(f"window: {w['steps']} steps of {w['particles']} particles ({w.get('frozen_particles', 0)} "
      f"frozen), loop wall {w['loop_time_s']:.1f} s, CPU {w['loop_cpu_time_s']:.1f} s, "
      f"{w['particle_steps_per_s']:.4g} particle-steps/s, torque {w['mean_torque_n_m']:.4g} N m")
print(f"projected_80s_wall_h={proj / 3600:.2f} threads={threads} "
      f"(CPU-time projection {w['loop_cpu_time_s'] * 80.0 / window / 3600:.2f} core-h)")
PY
