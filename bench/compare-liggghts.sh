#!/usr/bin/env bash
# icedrill vs LIGGGHTS 3.8 on the same particles, contact law, materials, step, skin and
# step count, one core each:
#   (a) the settled reference bed (~18.7k spheres) at rest in the bucket with its walls;
#   (b) the auger plunging into the same bed (40,000 steps, 18 mm), run by icedrill twice:
#       as is, and with the far field frozen (bed.freeze: more than FREEZE_BELOW_MM below the bit,
#       thawed as it descends), which counts for the speed only if its drill torque stays
#       within 5 % of the unfrozen run's.
# Both codes start from the bed that icedrill settled and exported as a LIGGGHTS data file
# (velocities zero, no contact history). Prints physics checksums (mean coordination number,
# total kinetic energy, drill torque in (b): the mean over the last 20,000 steps) with their
# relative differences, then the speed lines; the last line is case (a), the line before it
# case (b):
#   icedrill=<particle-steps/s> liggghts=<particle-steps/s> ratio=<icedrill/liggghts>
# Particle-steps/s = all particles × steps / time of the stepping loop. The time is the CPU
# time of the loop (the machine is shared; for a single-threaded run CPU time is the time
# the core spent on it); wall-clock figures are printed beside them, with the 1 → 2 thread
# speed-up of icedrill's loop.
# Every run is repeated REPS times (default 1), the codes alternating, and the timings
# quoted are medians over the repetitions (the checksums are the same in every repetition).
# Usage: bench/compare-liggghts.sh [work-folder]   (ICEDRILL=path/to/icedrill, REPS=N)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [[ ${1:-} == --heat ]]; then shift; exec "$here/compare-liggghts-heat.sh" "$@"; fi
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
LIGGGHTS=${LIGGGHTS:-liggghts}
REPS=${REPS:-1}
CASES=${CASES:-ab}  # "a": case (a) alone (a quick speed check; its line is then the only one)
work=${1:-${TMPDIR:-/tmp}/icedrill-compare-liggghts}
mkdir -p "$work"
cd "$work"
cp "$here"/liggghts/case_bed.json "$here"/liggghts/case_drill.json "$here"/liggghts/in.bed \
   "$here"/liggghts/in.drill .
# (b) with the far field frozen: the same scenario plus bed.freeze (the bed cache ignores it),
# everything more than FREEZE_BELOW_MM (default 60) below the bit, thawed as the bit descends
# (follow_drill). Over bed seeds the freeze raises the torque (35 mm: +15 +- 9 % over four
# seeds; 60 mm: +10 +- 3.5 % over eight, bench/README.md "Session 15: the frozen far field on
# bed seeds"), which one seed's comparison cannot show; so case (b)'s speed line uses the free
# run unless FROZEN_COUNTS=1 says a study over seeds has put the frozen run's torque within 5 %.
python3 - "${FREEZE_BELOW_MM:-60}" <<'PY'
import json, sys
d = json.load(open("case_drill.json"))
d["bed"]["freeze"] = {"enabled": True, "radius_mm": 1000.0, "below_mm": float(sys.argv[1]),
                      "follow_drill": True}
json.dump(d, open("case_drill_frozen.json", "w"), indent=1)
PY

# Export (settles the bed once; both cases share it through the bed cache).
"$ICEDRILL" simulate -s case_bed.json --export-liggghts a --threads 2 > /dev/null
"$ICEDRILL" simulate -s case_drill.json --export-liggghts b --threads 2 > /dev/null
cp in.bed a/
cp in.drill b/

steps_of() { "$ICEDRILL" simulate -s "$1" --dry-run --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["steps"])'; }
cpu_of() {  # CPU seconds (user+sys) of a command; its stdout goes to $1
  /usr/bin/time -o cpu.tmp -f '%U %S' "${@:2}" > "$1" 2> /dev/null
  python3 -c "import sys; u,s=open('cpu.tmp').read().split()[-2:]; print(float(u)+float(s))"
}

run_case() {  # case-dir scenario input steps rep [extra liggghts vars...]
  local dir=$1 scen=$2 input=$3 steps=$4 rep=$5
  shift 5
  ( cd "$dir"
    # LIGGGHTS: loop CPU = CPU(run N) − CPU(run 0) (setup: reading data, mesh, lists).
    c0=$(cpu_of lig0.out "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps 0 "$@")
    c1=$(cpu_of lig.out "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps "$steps" "$@")
    echo "$c0 $c1" > "lig.cpu.$rep"
    cp lig.out "lig.out.$rep" )
  # icedrill from the work folder, where the bed cache (.icedrill-cache) is.
  "$ICEDRILL" simulate -s "$scen" -o "$dir/run1.h5" --threads 1 --json \
    --series-csv "$dir/series1.csv" > "$dir/ice1.$rep.json"
  "$ICEDRILL" simulate -s "$scen" -o "$dir/run2.h5" --threads 2 --json > "$dir/ice2.$rep.json"
}

steps_a=$(steps_of case_bed.json)
steps_b=$(steps_of case_drill.json)
win_b=$((steps_b / 2))
mkdir -p bf
for ((rep = 1; rep <= REPS; ++rep)); do
  run_case a case_bed.json in.bed "$steps_a" "$rep"
  [[ $CASES == a ]] && continue
  run_case b case_drill.json in.drill "$steps_b" "$rep" -var nwin "$win_b"
  "$ICEDRILL" simulate -s case_drill_frozen.json -o bf/run1.h5 --threads 1 --json \
    --series-csv bf/series1.csv > "bf/ice1.$rep.json"
  "$ICEDRILL" simulate -s case_drill_frozen.json -o bf/run2.h5 --threads 2 --json > "bf/ice2.$rep.json"
done

python3 - "$steps_a" "$steps_b" "$win_b" "$REPS" "$CASES" <<'PY'
import csv, json, os, re, statistics, sys
steps = {"a": int(sys.argv[1]), "b": int(sys.argv[2])}
win = int(sys.argv[3])
reps = range(1, int(sys.argv[4]) + 1)
med = statistics.median

def runs(folder, threads):
    return [json.load(open(f"{folder}/ice{threads}.{r}.json")) for r in reps]

def timing(folder, key):
    """Median over the repetitions of a key of the 1-thread runs, and of the 1 -> 2 thread
    speed-up of the loop's wall time (pairs from the same repetition)."""
    one, two = runs(folder, 1), runs(folder, 2)
    return (med(x[key] for x in one),
            med(a["loop_time_s"] / b["loop_time_s"] for a, b in zip(one, two)))

def block_stats(values):
    """Mean and its standard error from consecutive 1000-step block means."""
    m = sum(values) / len(values)
    var = sum((v - m) ** 2 for v in values) / max(1, len(values) - 1)
    return m, (var / len(values)) ** 0.5

def window_torque(folder, dt):
    """Drill torque of the contact forces (rolling couples excluded, as LIGGGHTS's mesh
    torque) over the last `win` steps, as 1000-step block means from the series (whose
    samples are 500-step interval means)."""
    rows = list(csv.DictReader(open(f"{folder}/series1.csv")))
    t_end = float(rows[-1]["time"])
    sel = [float(r["torque"]) - float(r["torque_couple"])
           for r in rows[1:] if float(r["time"]) > t_end - win * dt + 1e-12]
    return block_stats([(sel[k] + sel[k + 1]) / 2 for k in range(0, len(sel) - 1, 2)])

def liggghts_torque_blocks(out, nsteps):
    """LIGGGHTS's instantaneous torque printed every 1000 steps over the window (for the
    spread only; the checksum itself is the mean over every step of the window)."""
    vals, on = [], False
    for line in out.splitlines():
        f = line.split()
        if f[:2] == ["Step", "Atoms"]:
            on = True
            continue
        if on and len(f) == 7 and f[0].isdigit():
            if int(f[0]) > nsteps - win:
                vals.append(float(f[5]))
        elif on and f and f[0] == "Loop":
            on = False
    return block_stats(vals)

lines = []
ok = True
def check(case, name, a, b):
    global ok
    rel = abs(a - b) / max(abs(b), 1e-300)
    ok &= rel <= 0.05
    print(f"case ({case}) checksum {name}: icedrill={a:.6g} liggghts={b:.6g} "
          f"rel.diff={100*rel:.2f}% {'ok' if rel <= 0.05 else 'OUTSIDE 5%'}")

cases = ("b", "a") if sys.argv[5] != "a" else ("a",)
for case in cases:
    ice1 = runs(case, 1)[0]
    out = open(f"{case}/lig.out.1").read()
    cpus = [list(map(float, open(f"{case}/lig.cpu.{r}").read().split())) for r in reps]
    lig_cpu = med(c1 - c0 for c0, c1 in cpus)
    loop = med(float(re.search(r"Loop time of ([0-9.eE+-]+)", open(f"{case}/lig.out.{r}").read())
                     .group(1)) for r in reps)
    natoms = int(re.search(r"Loop time of .* with (\d+) atoms", out).group(1))
    chk = dict(re.findall(r"(\w+)=([-0-9.eE+]+)", out.split("CHECKSUM", 1)[1].splitlines()[0]))
    n, st = ice1["particles"], ice1["steps"]
    assert n == natoms and st == steps[case], (n, natoms, st, steps[case])
    check(case, "coordination", ice1["mean_coordination"], float(chk["coordination"]))
    check(case, "kinetic_energy_J", ice1["kinetic_energy_j"], float(chk["ke_total"]))
    ps = n * st
    ice_cpu, speedup = timing(case, "loop_cpu_time_s")
    ice_wall, _ = timing(case, "loop_time_s")
    ice_wall2 = med(x["loop_time_s"] for x in runs(case, 2))
    label = ""
    if case == "b":
        tq, tq_se = window_torque("b", ice1["timestep_s"])
        lig_tq = float(chk["torque"])
        _, lig_se = liggghts_torque_blocks(out, st)
        check(case, "torque_Nm", tq, lig_tq)
        comb = (tq_se ** 2 + lig_se ** 2) ** 0.5
        print(f"case (b) torque spread: icedrill {tq:.4g} +- {tq_se:.2g} (s.e. of 1000-step "
              f"blocks), liggghts {lig_tq:.4g} +- {lig_se:.2g} (from its 1000-step samples); "
              f"difference {abs(tq - lig_tq) / comb:.2f} combined s.e.")
        fr1 = runs("bf", 1)[0]
        fr_cpu, fr_speedup = timing("bf", "loop_cpu_time_s")
        tqf, tqf_se = window_torque("bf", fr1["timestep_s"])
        relf = abs(tqf - tq) / abs(tq)
        print(f"case (b) frozen far field (following the bit): {fr1['frozen_particles']} of "
              f"{n} particles frozen at the start, {fr1.get('thawed_particles', 0)} thawed; "
              f"torque {tqf:.6g} +- {tqf_se:.2g} vs {tq:.6g} unfrozen (rel.diff {100*relf:.2f}%, "
              f"{'within' if relf <= 0.05 else 'OUTSIDE'} 5%); loop CPU s {fr_cpu:.3f}, "
              f"2-thread speed-up {fr_speedup:.2f}x")
        print(f"case (b) frozen far field: icedrill={ps/fr_cpu:.4g} liggghts={ps/lig_cpu:.4g} "
              f"ratio={lig_cpu/fr_cpu:.3f} (the speed line counts it only with FROZEN_COUNTS=1)")
        if os.environ.get("FROZEN_COUNTS") == "1":
            ice_cpu, label = fr_cpu, " (frozen far field)"
    print(f"case ({case}) {n} particles x {st} steps, medians of {len(reps)}; loop CPU s: "
          f"icedrill {ice_cpu:.3f}, liggghts {lig_cpu:.3f}; loop wall s: icedrill {ice_wall:.3f} "
          f"(2 threads {ice_wall2:.3f}, speed-up {speedup:.2f}x), "
          f"liggghts {loop:.3f} (wall ratio {loop/ice_wall:.2f})")
    lines.append(f"icedrill={ps/ice_cpu:.4g} liggghts={ps/lig_cpu:.4g} ratio={lig_cpu/ice_cpu:.3f}")
    if label:
        print(f"case ({case}) speed line below uses the run with the{label}")
print("checksums:", "all within 5%" if ok else "NOT all within 5%")
for line in lines:  # (b), then (a): the last line
    print(line)
PY
