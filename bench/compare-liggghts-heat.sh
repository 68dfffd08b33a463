#!/usr/bin/env bash
# icedrill vs LIGGGHTS 3.8 with contact conduction on: case (a) of bench/compare-liggghts.sh
# (the settled reference bed of ~18.7k spheres at rest in the bucket, same contact law,
# materials, step, skin and step count, one core each), with its top half hot.
#   LIGGGHTS: fix heat/gran/conduction (contact_area overlap), thermalConductivity k/√(2π)
#             (PHYSICS.md §5: its overlap-area flux is √(2π) × Eq. 1), thermalCapacity c.
#   icedrill: one lane, the term contact_conduction alone, no contact-radius correction (the
#             model LIGGGHTS runs), walls adiabatic in both.
# Particles whose centre is at or above the split plane z_s (the widest gap between particle
# centres near the bed's mid-height) start at 300 K, the rest at 100 K. Heat checksum: the
# rise of the cold half's mass-weighted mean temperature over the run (particles with centre
# below z_s at the end; icedrill's heat "sample" region is set to that half), within 5 %.
# icedrill is run with its default thermal step (heat.thermal_dt_s 1 ms: the heat model
# advances every 222 mechanical steps from each contact's ∫a dt over them) and, for
# comparison, with a thermal update every mechanical step (thermal_dt_s 0) as LIGGGHTS does.
# Both codes are also run without heat, for their conduction overhead.
# Prints the checksums with their relative differences, the loop CPU times, the overheads,
# the every-step speed line, and as its LAST line (the default thermal step):
#   icedrill=<particle-steps/s> liggghts=<particle-steps/s> ratio=<icedrill/liggghts>
# Times are CPU times of the stepping loop (icedrill: --json loop_cpu_time_s; LIGGGHTS: CPU of
# the run minus CPU of the same input with 0 steps), medians over REPS repetitions.
# Usage: bench/compare-liggghts.sh --heat [work-folder]
#        (or bench/compare-liggghts-heat.sh [work-folder])
# Environment: ICEDRILL, LIGGGHTS (binaries), REPS (1), K (50.5 W/(m·K), Eq. 1's k), C (600
# J/(kg·K)), ICEDRILL_BED_CACHE (a .icedrill-cache folder to copy, e.g. from an earlier
# compare-liggghts.sh work folder, to skip settling the bed).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ICEDRILL=${ICEDRILL:-$here/../build/bin/icedrill}
LIGGGHTS=${LIGGGHTS:-liggghts}
REPS=${REPS:-1}
K=${K:-50.5}
C=${C:-600}
work=${1:-${TMPDIR:-/tmp}/icedrill-compare-liggghts-heat}
if ! command -v "$LIGGGHTS" > /dev/null; then
  echo "liggghts is not installed (Debian package liggghts); nothing to compare"
  exit 0
fi
mkdir -p "$work"
cd "$work"
cp "$here"/liggghts/case_bed.json "$here"/liggghts/in.bed "$here"/liggghts-heat/in.bed_heat \
   "$here"/liggghts-heat/case_bed_heat.json .
if [[ ! -d .icedrill-cache && -n ${ICEDRILL_BED_CACHE:-} && -d $ICEDRILL_BED_CACHE ]]; then
  cp -r "$ICEDRILL_BED_CACHE" .icedrill-cache
fi

# Export the settled bed (settles it once into the bed cache; the heat scenario shares it).
"$ICEDRILL" simulate -s case_bed.json --export-liggghts a --threads 2 > /dev/null
cp in.bed in.bed_heat a/

# The split plane and the icedrill heat scenarios for this bed.
read -r zsplit ncold < <(python3 - <<'PY'
import json, re
lines = open("a/bed.data").read().split("Atoms", 1)[1].split("Velocities", 1)[0].splitlines()
z = sorted(float(l.split()[6]) for l in lines if len(l.split()) >= 7)
n = len(z)
# Widest gap between consecutive centre heights among the middle 10 % of the bed.
k = max(range(int(0.45 * n), int(0.55 * n)), key=lambda q: z[q] - z[q - 1])
zs = 0.5 * (z[k - 1] + z[k])
# With drill.geometry "none" the mechanics holds the absent drill's tip at z = 0; the heat
# sample region is relative to it. The count below is checked against icedrill's region.
print(f"{zs:.17g} {sum(1 for v in z if v < zs)}")
PY
)
python3 - "$zsplit" "$K" "$C" <<'PY'
import json, sys
zs, k, c = map(float, sys.argv[1:])
tip0 = 0.0
d = json.load(open("case_bed_heat.json"))
d["materials"]["soil"].update(thermal_conductivity=k, specific_heat=c,
                              initial_temperature_c=100.0 - 273.15)
h = d["heat"]
h["initial_regions"] = [{"box_mm": [-1e3, 1e3, -1e3, 1e3, 1e3 * zs, 1e3],
                         "temperature_c": 300.0 - 273.15}]
# The sample region (coaxial, relative to the drill tip at tip0): from 1 mm below
# the floor up to the split plane, wider than the bucket.
h["sample"] = {"diameter_mm": 200.0, "offset_mm": 1e3 * (-0.001 - tip0),
               "height_mm": 1e3 * (zs + 0.001)}
h["thermal_dt_s"] = 0.001
json.dump(d, open("heat_sub.json", "w"), indent=1)
h["thermal_dt_s"] = 0.0
json.dump(d, open("heat_every.json", "w"), indent=1)
PY
KL=$(python3 -c "import math; print(repr($K / math.sqrt(2 * math.pi)))")
steps=$("$ICEDRILL" simulate -s case_bed.json --dry-run --json |
        python3 -c 'import json,sys; print(json.load(sys.stdin)["steps"])')
echo "split plane z_s = $zsplit m; k = $K W/(m K) (LIGGGHTS k/sqrt(2 pi) = $KL), c = $C J/(kg K), $steps steps, $REPS repetition(s)"

cpu_of() {  # CPU seconds (user+sys) of a command; its stdout goes to $1
  /usr/bin/time -o cpu.tmp -f '%U %S' "${@:2}" > "$1" 2> /dev/null
  python3 -c "import sys; u,s=open('cpu.tmp').read().split()[-2:]; print(float(u)+float(s))"
}
lig() {  # tag input extra-vars...: writes a/lig_<tag>_<rep>.{out,cpu}
  local tag=$1 input=$2
  shift 2
  ( cd a
    c0=$(cpu_of "lig_${tag}0_$rep.out" "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps 0 "$@")
    c1=$(cpu_of "lig_${tag}_$rep.out" "$LIGGGHTS" -in "$input" -echo none -log none -var nsteps "$steps" "$@")
    echo "$c0 $c1" > "lig_${tag}_$rep.cpu" )
}
ice() {  # tag scenario: writes a/ice_<tag>_<rep>.json (from the work folder: the bed cache)
  "$ICEDRILL" simulate -s "$2" -o "a/ice_$1_$rep.h5" --threads 1 --json > "a/ice_$1_$rep.json"
}
runs=("lig heat in.bed_heat -var kl $KL -var cp $C -var zsplit $zsplit -var tcold 100 -var thot 300"
      "ice sub heat_sub.json" "ice every heat_every.json" "lig mech in.bed" "ice mech case_bed.json")
for ((rep = 1; rep <= REPS; ++rep)); do  # the order rotates between repetitions (load drifts)
  for ((q = 0; q < ${#runs[@]}; ++q)); do
    ${runs[(q + rep - 1) % ${#runs[@]}]}
  done
done

python3 - "$steps" "$REPS" "$ncold" <<'PY'
import json, re, statistics, sys
steps, reps, ncold = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
def lig(tag, rep):
    out = open(f"a/lig_{tag}_{rep}.out").read()
    c0, c1 = map(float, open(f"a/lig_{tag}_{rep}.cpu").read().split())
    natoms = int(re.search(r"Loop time of .* with (\d+) atoms", out).group(1))
    chk = dict(re.findall(r"(\w+)=([-0-9.eE+]+)", out.split("CHECKSUM", 1)[1].splitlines()[0]))
    return c1 - c0, natoms, chk
def ice(tag, rep):
    return json.load(open(f"a/ice_{tag}_{rep}.json"))
_, natoms, chk = lig("heat", 1)
_, _, chk_mech = lig("mech", 1)
sub, every, mech = ice("sub", 1), ice("every", 1), ice("mech", 1)
n = sub["particles"]
assert n == natoms and sub["steps"] == steps == every["steps"] == mech["steps"], (n, natoms)
for j in (sub, every):
    got = j["lanes"][0]["sample_particles"]
    if got != ncold:
        sys.exit(f"icedrill's sample region holds {got} particles, the cold half {ncold}: "
                 "the region does not match the cold half (drill tip not at z = 0?)")
def rise(j):  # cold half's mean temperature rise, K (initial 100 K)
    return j["lanes"][0]["sample_mean_temperature_c"] + 273.15 - 100.0
ok = True
def check(name, a, b):
    global ok
    rel = abs(a - b) / max(abs(b), 1e-300)
    ok &= rel <= 0.05
    print(f"case (a) heat checksum {name}: icedrill={a:.6g} liggghts={b:.6g} "
          f"rel.diff={100 * rel:.3f}% {'ok' if rel <= 0.05 else 'OUTSIDE 5%'}")
check("coordination", sub["mean_coordination"], float(chk["coordination"]))
check("kinetic_energy_J", sub["kinetic_energy_j"], float(chk["ke_total"]))
check("cold_half_rise_K", rise(sub), float(chk["cold_rise_K"]))
check("cold_half_rise_K (icedrill thermal step every step)", rise(every), float(chk["cold_rise_K"]))
print(f"  cold half: {sub['lanes'][0]['sample_particles']} particles in icedrill; "
      f"energy balance error {sub['lanes'][0]['energy_balance_relative_error']:.2e}; "
      f"heat sub-steps per thermal step (most) {sub['lanes'][0]['max_stable_substeps']}")
print("checksums:", "all within 5%" if ok else "NOT all within 5%")
med = statistics.median
L = {t: med(lig(t, r)[0] for r in range(1, reps + 1)) for t in ("heat", "mech")}
I = {t: med(ice(t, r)["loop_cpu_time_s"] for r in range(1, reps + 1)) for t in ("sub", "every", "mech")}
def spread(xs):
    return f"{med(xs):.3f}" if len(xs) == 1 else f"{med(xs):.3f} ({min(xs):.3f}-{max(xs):.3f})"
print(f"case (a) {n} particles x {steps} steps; loop CPU s, median (range) of {reps}: "
      f"liggghts heat {spread([lig('heat', r)[0] for r in range(1, reps + 1)])}, "
      f"mechanics {spread([lig('mech', r)[0] for r in range(1, reps + 1)])}; icedrill heat "
      f"{spread([ice('sub', r)['loop_cpu_time_s'] for r in range(1, reps + 1)])}, every step "
      f"{spread([ice('every', r)['loop_cpu_time_s'] for r in range(1, reps + 1)])}, mechanics "
      f"{spread([ice('mech', r)['loop_cpu_time_s'] for r in range(1, reps + 1)])}")
print(f"conduction overhead on the mechanics-only loop: "
      f"liggghts {100 * (L['heat'] / L['mech'] - 1):+.1f}%, "
      f"icedrill {100 * (I['sub'] / I['mech'] - 1):+.1f}% "
      f"(every step {100 * (I['every'] / I['mech'] - 1):+.1f}%)")
ps = n * steps
print(f"mechanics only: icedrill={ps / I['mech']:.4g} liggghts={ps / L['mech']:.4g} "
      f"ratio={L['mech'] / I['mech']:.3f}")
print(f"heat, icedrill thermal update every step: icedrill={ps / I['every']:.4g} "
      f"liggghts={ps / L['heat']:.4g} ratio={L['heat'] / I['every']:.3f}")
print(f"icedrill={ps / I['sub']:.4g} liggghts={ps / L['heat']:.4g} ratio={L['heat'] / I['sub']:.3f}")
PY
