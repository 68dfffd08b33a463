#!/usr/bin/env bash
# What heat costs on top of the mechanics: examples/drilling/small.json (1,893 spheres, auger at
# 200 rpm, bed from the cache) run for --stop-time seconds, one thread, in four variants:
#   mech     heat.enabled false (mechanics only)
#   cond     contact_conduction alone, one lane
#   paper    the paper's four terms (contact and drill conduction, friction, drill axial), one lane
#   lanes30  the paper's terms with 30 lanes (k 1–100 W/(m K), c_p 200–925 J/(kg K))
# all with small.json's thermal step (heat.thermal_dt_s 0.5 ms). The variants run in turn, REPS
# times; printed are the medians of the stepping loop's CPU time (--json loop_cpu_time_s) and of
# the process CPU time (user + sys), and each variant's overhead over `mech` (and lanes30's over
# `paper`). With ICEDRILL_B set, the same runs are made with that binary too, alternating with
# ICEDRILL's, and both are printed (to compare two builds side by side on one machine).
# Usage: bench/heat-overhead.sh [work-folder]   (ICEDRILL, ICEDRILL_B, REPS (3), STOP (0.05))
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
ICEDRILL_B=${ICEDRILL_B:-}
REPS=${REPS:-3}
STOP=${STOP:-0.05}
work=${1:-${TMPDIR:-/tmp}/icedrill-heat-overhead}
mkdir -p "$work"
cd "$work"
python3 - "$here/../examples/drilling/small.json" <<'PY'
import copy, json, sys
base = json.load(open(sys.argv[1]))
def variant(name, heat):
    d = copy.deepcopy(base)
    d["heat"] = heat
    json.dump(d, open(f"{name}.json", "w"), indent=1)
paper = {k: v for k, v in base["heat"].items() if k != "lanes"}
variant("mech", {**paper, "enabled": False})
variant("cond", {**paper, "terms": ["contact_conduction"]})
variant("paper", paper)
lanes = [{"name": f"l{q}", "set": {"materials.soil.thermal_conductivity": 1 + 99 * q / 29,
                                   "materials.soil.specific_heat": 200 + 725 * q / 29}}
         for q in range(30)]
variant("lanes30", {**paper, "lanes": lanes})
PY
bins=("$ICEDRILL")
[[ -n $ICEDRILL_B ]] && bins+=("$ICEDRILL_B")
# Settle the bed once (not timed).
"$ICEDRILL" simulate -s mech.json -o settle.h5 --stop-time 0 > /dev/null
for ((rep = 1; rep <= REPS; ++rep)); do
  for v in mech cond paper lanes30; do
    for b in "${!bins[@]}"; do
      /usr/bin/time -o "cpu_${b}_${v}_$rep" -f '%U %S' "${bins[$b]}" simulate -s "$v.json" \
        -o "run_${b}_$v.h5" --threads 1 --stop-time "$STOP" --json > "out_${b}_${v}_$rep.json"
    done
  done
done
python3 - "$REPS" "${#bins[@]}" "${bins[@]}" <<'PY'
import json, statistics, sys
reps, nb = int(sys.argv[1]), int(sys.argv[2])
names = sys.argv[3:]
for b in range(nb):
    loop, proc = {}, {}
    for v in ("mech", "cond", "paper", "lanes30"):
        loop[v] = statistics.median(json.load(open(f"out_{b}_{v}_{r}.json"))["loop_cpu_time_s"]
                                    for r in range(1, reps + 1))
        proc[v] = statistics.median(sum(map(float, open(f"cpu_{b}_{v}_{r}").read().split()[-2:]))
                                    for r in range(1, reps + 1))
    j = json.load(open(f"out_{b}_mech_1.json"))
    print(f"{names[b]}: {j['particles']} particles x {j['steps']} steps, medians of {reps}")
    print(f"  {'variant':8} {'loop CPU s':>10} {'vs mech':>8} {'process CPU s':>13} {'vs mech':>8}")
    for v in loop:
        print(f"  {v:8} {loop[v]:10.3f} {100 * (loop[v] / loop['mech'] - 1):+7.1f}% "
              f"{proc[v]:13.3f} {100 * (proc[v] / proc['mech'] - 1):+7.1f}%")
    print(f"  30 lanes vs 1 lane (paper terms): loop {100 * (loop['lanes30'] / loop['paper'] - 1):+.1f}%, "
          f"process {100 * (proc['lanes30'] / proc['paper'] - 1):+.1f}%")
PY
