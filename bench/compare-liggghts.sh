#!/usr/bin/env bash
# icedrill vs LIGGGHTS 3.8 on the same particles, contact law, materials, step, skin and
# step count, one core each:
#   (a) the settled reference bed (~18.7k spheres) at rest in the bucket with its walls;
#   (b) the auger plunging into the same bed (10,000 steps).
# Both codes start from the bed that icedrill settled and exported as a LIGGGHTS data file
# (velocities zero, no contact history). Prints physics checksums (mean coordination number,
# total kinetic energy, drill torque in (b)) with their relative differences, then the
# speed lines; the last line is case (a), the line before it case (b):
#   icedrill=<particle-steps/s> liggghts=<particle-steps/s> ratio=<icedrill/liggghts>
# Particle-steps/s = all particles × steps / time of the stepping loop. The time is the CPU
# time of the loop (the machine is shared; for a single-threaded run CPU time is the time
# the core spent on it); wall-clock figures are printed beside them.
# Usage: bench/compare-liggghts.sh [work-folder]   (ICEDRILL=path/to/icedrill to override)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [[ ${1:-} == --heat ]]; then shift; exec "$here/compare-liggghts-heat.sh" "$@"; fi
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
LIGGGHTS=${LIGGGHTS:-liggghts}
work=${1:-${TMPDIR:-/tmp}/icedrill-compare-liggghts}
mkdir -p "$work"
cd "$work"
cp "$here"/liggghts/case_bed.json "$here"/liggghts/case_drill.json "$here"/liggghts/in.bed \
   "$here"/liggghts/in.drill .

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

run_case() {  # case-dir scenario input steps threads
  local dir=$1 scen=$2 input=$3 steps=$4
  ( cd "$dir"
    # LIGGGHTS: loop CPU = CPU(run N) − CPU(run 0) (setup: reading data, mesh, lists).
    c0=$(cpu_of lig0.out "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps 0)
    c1=$(cpu_of lig.out "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps "$steps")
    echo "$c0 $c1" > lig.cpu )
  # icedrill from the work folder, where the bed cache (.icedrill-cache) is.
  "$ICEDRILL" simulate -s "$scen" -o "$dir/run1.h5" --threads 1 --json > "$dir/ice1.json"
  "$ICEDRILL" simulate -s "$scen" -o "$dir/run2.h5" --threads 2 --json > "$dir/ice2.json"
}

steps_a=$(steps_of case_bed.json)
steps_b=$(steps_of case_drill.json)
run_case a case_bed.json in.bed "$steps_a"
run_case b case_drill.json in.drill "$steps_b"

python3 - "$steps_a" "$steps_b" <<'PY'
import json, re, sys
steps = {"a": int(sys.argv[1]), "b": int(sys.argv[2])}
lines = []
ok = True
for case in ("b", "a"):
    ice1 = json.load(open(f"{case}/ice1.json"))
    ice2 = json.load(open(f"{case}/ice2.json"))
    out = open(f"{case}/lig.out").read()
    c0, c1 = map(float, open(f"{case}/lig.cpu").read().split())
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", out).group(1))
    natoms = int(re.search(r"Loop time of .* with (\d+) atoms", out).group(1))
    chk = dict(re.findall(r"(\w+)=([-0-9.eE+]+)", out.split("CHECKSUM", 1)[1].splitlines()[0]))
    n, st = ice1["particles"], ice1["steps"]
    assert n == natoms and st == steps[case], (n, natoms, st, steps[case])
    pairs = [("coordination", ice1["mean_coordination"], float(chk["coordination"])),
             ("kinetic_energy_J", ice1["kinetic_energy_j"], float(chk["ke_total"]))]
    if case == "b":
        pairs.append(("torque_Nm", ice1["mean_torque_n_m"], float(chk["torque"])))
    for name, a, b in pairs:
        rel = abs(a - b) / max(abs(b), 1e-300)
        ok &= rel <= 0.05
        print(f"case ({case}) checksum {name}: icedrill={a:.6g} liggghts={b:.6g} "
              f"rel.diff={100*rel:.2f}% {'ok' if rel <= 0.05 else 'OUTSIDE 5%'}")
    ps = n * st
    ice_cpu, lig_cpu = ice1["loop_cpu_time_s"], c1 - c0
    print(f"case ({case}) {n} particles x {st} steps; loop CPU s: icedrill {ice_cpu:.3f}, "
          f"liggghts {lig_cpu:.3f}; loop wall s: icedrill {ice1['loop_time_s']:.3f} "
          f"(2 threads {ice2['loop_time_s']:.3f}, speed-up {ice1['loop_time_s']/ice2['loop_time_s']:.2f}x), "
          f"liggghts {loop:.3f} (wall ratio {loop/ice1['loop_time_s']:.2f})")
    lines.append(f"icedrill={ps/ice_cpu:.4g} liggghts={ps/lig_cpu:.4g} ratio={lig_cpu/ice_cpu:.3f}")
print("checksums:", "all within 5%" if ok else "NOT all within 5%")
print(lines[0])  # (b)
print(lines[1])  # (a): last line
PY
