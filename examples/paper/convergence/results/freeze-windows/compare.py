#!/usr/bin/env python3
"""compare.py LABEL T0: the plain and the --thaw continuation of one checkpoint over the same window.
Mean torque and force over the window with a standard error from 0.5-s block means, the
difference of the two, drive work over the window, and each lane's bit and collected-sample
temperatures at the window's end from the --json summaries."""
import csv, json, statistics, sys

label = sys.argv[1]
def series(mode):
    rows = list(csv.DictReader(open(f"{label}-{mode}.csv")))
    return [{k: float(v) for k, v in r.items()} for r in rows]
T0 = float(sys.argv[2])
def window(rows):
    start = max(i for i, r in enumerate(rows) if r["time"] <= T0 + 1e-6)
    return rows[start], rows[start + 1:]
def blocks(w, key, width=0.5):
    t0 = w[0]["time"] - 0.01
    out = {}
    for r in w:
        out.setdefault(int((r["time"] - t0 - 1e-9) // width), []).append(r[key])
    return [statistics.fmean(v) for v in out.values() if len(v) >= 0.9 * width / 0.01]
res = {}
for mode in ("plain", "thaw"):
    r0, w = window(series(mode))
    t0 = r0["time"]
    s = json.load(open(f"{label}-{mode}.json"))
    d = {"t0": t0, "t1": w[-1]["time"], "depth0_mm": r0["depth"] * 1e3,
         "depth1_mm": w[-1]["depth"] * 1e3}
    for key in ("torque", "force"):
        b = blocks(w, key)
        d[key] = statistics.fmean(r[key] for r in w)
        d[key + "_se"] = statistics.stdev(b) / len(b) ** 0.5
    d["work_J"] = w[-1]["work"] - r0["work"]
    d["frozen"] = s.get("frozen_particles"); d["thawed"] = s.get("thawed_particles")
    d["loop_wall_s"] = s["loop_time_s"]
    lanes = s.get("lanes", [])
    d["bit_c"] = [l.get("bit_temperature_c") for l in lanes]
    d["sample_c"] = [l.get("sample_mean_temperature_c") for l in lanes]
    d["fric_J"] = lanes[0]["frictional_heat_j"] if lanes else None
    res[mode] = d
p, t = res["plain"], res["thaw"]
print(f"{label}: t = {p['t0']:.3f}-{p['t1']:.3f} s, depth {p['depth0_mm']:.2f}-{p['depth1_mm']:.2f} mm; "
      f"frozen at the checkpoint {t['frozen']}, thawed {t['thawed']}")
for key in ("torque", "force"):
    se = (t[key + "_se"] ** 2 + p[key + "_se"] ** 2) ** 0.5
    print(f"  {key}: frozen {p[key]:.5g} +- {p[key+'_se']:.2g}, thawed {t[key]:.5g} +- {t[key+'_se']:.2g}; "
          f"frozen/thawed - 1 = {100*(p[key]/t[key]-1):+.1f} % (+- {100*se/t[key]:.1f} %)")
print(f"  work over the window: frozen {p['work_J']:.5g} J, thawed {t['work_J']:.5g} J ({100*(p['work_J']/t['work_J']-1):+.1f} %)")
if p["fric_J"] is not None:
    print(f"  frictional heat to the window's end (since t = 0): frozen {p['fric_J']:.5g} J, thawed {t['fric_J']:.5g} J")
print(f"  loop wall: frozen {p['loop_wall_s']}, thawed {t['loop_wall_s']}")
for i, (a, b) in enumerate(zip(p["bit_c"], t["bit_c"])):
    if a is not None and b is not None:
        print(f"  lane {i}: bit {a:.3f} vs {b:.3f} ({a-b:+.3f} K)", end="")
        sa, sb = p["sample_c"][i], t["sample_c"][i]
        print(f"; sample {sa:.3f} vs {sb:.3f} ({sa-sb:+.3f} K)" if sa is not None and sb is not None else "")
