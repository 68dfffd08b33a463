#!/usr/bin/env python3
"""Makes the concealed-effect benchmark (docs/diagnose.md, "Concealed benchmark").

Stages (run from the repository root, in order; each can be rerun alone):

  make_cases.py truth        write truth/truth_<run>.json (baseline.json with another bed seed,
                             run b also a finer timestep, and one thermal lane per hidden effect)
  make_cases.py simulate     icedrill simulate each truth scenario: ONE engine run per bed seed
                             carries every truth of that seed as a lane (truth/run_<run>.h5)
  make_cases.py export       icedrill diagnose --export-lanes: every lane as a noise-free CSV
                             (truth/lanes_<run>/<lane>.csv)
  make_cases.py recordings   thermocouple noise (white + AR(1)), offset, quantisation:
                             cases/<case>.csv (what the diagnosis reads) and truth/cases.json
                             (what only the scoring reads)

The diagnosis simulates baseline.json (bed seed 7, the standard timestep); the truths come
from bed seeds 46 and 47 (version 15; version 14: 38 and 39; version 13: 36 and 37; version 12: 34 and 35; version 11: 32 and 33; version 10: 30 and 31; version 9: 28 and 29; version 8: 26 and 27; versions 1 and 2: 8 and 9; version 3: 10 and 11; version 4:
12 and 13; version 5: 14 and 15; version 6: 16 and 17; version 7: 18 and 19), run b with
timestep_fraction 0.15 instead of 0.2: a different packing and contact history, so the
diagnosis cannot win by reproducing the truth's numerics (the "inverse crime").
"""
import json
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
ICEDRILL = os.environ.get("ICEDRILL", os.path.join(ROOT, "build", "bin", "icedrill"))
BASE_TERMS = ["contact_conduction", "drill_conduction", "friction", "drill_axial"]

# Truth runs: bed seed and solver changes against baseline.json (bed seed 7, fraction 0.2).
# Version 3 (session 9) had new truth beds (10 and 11), made after the diagnosis gained its
# contact-timing term on version 2's beds (8 and 9); version 4 (session 11) again, made after
# the member replays (session 10) and the leave-one-out bed share of the intervals (session
# 11) were written while reading version 3's diagnoses, so that the score is again on beds
# nobody looked at; version 5 (session 11) again, after the verdict's RMSE check was given the
# members replayed at the estimate while reading version 4's diagnoses; version 6 (session 12)
# again, made by the engine after two corrections (the drill's start clear of every sphere,
# and the drill contacts' heat booked at the full-step velocities of the whole kick); version 7
# (session 13) again, after the bed-realisation members were given a finer timestep on every
# second member (--realisation-step-scale) while reading version 6's diagnoses; version 8
# (session 13) again, after baseline.json (and so every truth) was given drill.start_trim 10
# while reading version 7's diagnoses (seeds 20-25 were settled for a look at start heights
# only, and are not used); version 9 (session 14) again, after the exact contact-timing shift
# and the bed null were written while reading version 8's diagnoses and null recordings on
# beds 40-45 (made for calibration only, never part of a version); version 10 (session 16)
# again, after the whiteness check after an AR fit was written on version 9's diagnoses;
# version 11 (session 17) again, after the declared groups were answered whole on versions
# 8-10's diagnoses.
# Version 12 (session 18) again, after the engine gained the heat pulse and the friction drift
# (two effects outside the library, neither a change of the diagnosis); version 13 (session
# 18) again, after the RMSE check against the bed floor was written on versions 10-12;
# version 14 (session 18) again, with a second, larger heat pulse (no change of the
# diagnosis); version 15 (session 21) again, after the local-change check was given the
# members' pseudo-recordings as its null and switched on, while reading versions 12-14's
# nulls and pulses (beds 40-45 are calibration beds, never part of a version).
RUNS = {
    "a": {"bed.seed": 46},
    "b": {"bed.seed": 47, "solver.timestep_fraction": 0.15},
}


def terms(*extra):
    return {"heat.terms": BASE_TERMS + list(extra)}


# One lane per hidden effect and magnitude. "candidate": the library name that is the right
# answer; "path": the parameter whose true value the scoring compares with the estimate.
LANES = [
    {"name": "null", "effect": "none", "set": {}},
    # heat terms the baseline leaves off
    {"name": "sensor_lag_lo", "effect": "sensor_lag", "path": "heat.sensor_lag.time_constant_s",
     "value": 0.15, "set": {**terms("sensor_lag"), "heat.sensor_lag.time_constant_s": 0.15}},
    {"name": "sensor_lag_hi", "effect": "sensor_lag", "path": "heat.sensor_lag.time_constant_s",
     "value": 0.6, "set": {**terms("sensor_lag"), "heat.sensor_lag.time_constant_s": 0.6}},
    {"name": "convection_lo", "effect": "convection", "path": "heat.convection.coefficient",
     "value": 3.0, "set": {**terms("convection"), "heat.convection.coefficient": 3.0}},
    {"name": "convection_hi", "effect": "convection", "path": "heat.convection.coefficient",
     "value": 15.0, "set": {**terms("convection"), "heat.convection.coefficient": 15.0}},
    {"name": "radiation_lo", "effect": "radiation", "path": "materials.drill.emissivity",
     "value": 0.5, "set": {**terms("radiation"), "materials.drill.emissivity": 0.5}},
    {"name": "radiation_hi", "effect": "radiation", "path": "materials.drill.emissivity",
     "value": 1.0, "set": {**terms("radiation"), "materials.drill.emissivity": 1.0}},
    {"name": "drive_power_lo", "effect": "drive_power_heat", "path": "heat.bit_source.efficiency",
     "value": 0.4, "set": {**terms("bit_source"), "heat.bit_source.mode": "drive_power",
                           "heat.bit_source.efficiency": 0.4}},
    {"name": "drive_power_hi", "effect": "drive_power_heat", "path": "heat.bit_source.efficiency",
     "value": 1.0, "set": {**terms("bit_source"), "heat.bit_source.mode": "drive_power",
                           "heat.bit_source.efficiency": 1.0}},
    {"name": "tdep_properties", "effect": "temperature_dependent_properties",
     "set": {"materials.soil.cp_model": "hayne2017", "materials.soil.k_model": "hayne2017",
             "materials.drill.cp_model": "nist304", "materials.drill.k_model": "nist304"}},
    # miscalibrated parameters (baseline: G_real 3e9 Pa, K_p 50.5, C_p 600, K_g 27.5, C_g 600)
    {"name": "contact_g_lo", "effect": "contact_conductance",
     "path": "heat.contact_conduction.real_shear_modulus", "value": 4e8,
     "set": {"heat.contact_conduction.real_shear_modulus": 4e8}},
    {"name": "contact_g_hi", "effect": "contact_conductance",
     "path": "heat.contact_conduction.real_shear_modulus", "value": 1e9,
     "set": {"heat.contact_conduction.real_shear_modulus": 1e9}},
    # Version 2 (session 8): the conduction-type magnitudes are several packing spreads (the
    # bit's change over the second differs by about 20 % between beds): factors on the bit's
    # change (through the harmonic mean of K_p and K_g over C_g) of 0.35 / 0.15 (soil k 8, 3),
    # 0.39 / 2.0 (drill k 8, 120) and 1.7 / 2.4 (drill c_p 350, 250). Version 1 had 25 / 100,
    # 12 / 45 and 450 / 780 (factors 0.73-1.32, one or two spreads).
    {"name": "soil_k_lo", "effect": "soil_conductivity",
     "path": "materials.soil.thermal_conductivity", "value": 8.0,
     "set": {"materials.soil.thermal_conductivity": 8.0}},
    {"name": "soil_k_hi", "effect": "soil_conductivity",
     "path": "materials.soil.thermal_conductivity", "value": 3.0,
     "set": {"materials.soil.thermal_conductivity": 3.0}},
    {"name": "soil_cp_lo", "effect": "soil_specific_heat", "path": "materials.soil.specific_heat",
     "value": 400.0, "set": {"materials.soil.specific_heat": 400.0}},
    {"name": "soil_cp_hi", "effect": "soil_specific_heat", "path": "materials.soil.specific_heat",
     "value": 900.0, "set": {"materials.soil.specific_heat": 900.0}},
    {"name": "drill_k_lo", "effect": "drill_conductivity",
     "path": "materials.drill.thermal_conductivity", "value": 8.0,
     "set": {"materials.drill.thermal_conductivity": 8.0}},
    {"name": "drill_k_hi", "effect": "drill_conductivity",
     "path": "materials.drill.thermal_conductivity", "value": 120.0,
     "set": {"materials.drill.thermal_conductivity": 120.0}},
    {"name": "drill_cp_lo", "effect": "drill_specific_heat", "path": "materials.drill.specific_heat",
     "value": 350.0, "set": {"materials.drill.specific_heat": 350.0}},
    {"name": "drill_cp_hi", "effect": "drill_specific_heat", "path": "materials.drill.specific_heat",
     "value": 250.0, "set": {"materials.drill.specific_heat": 250.0}},
    # outside the library: the initial temperature field is not a candidate
    {"name": "ool_warm_pocket", "effect": "out_of_library",
     "description": "a warm inclusion (-60 C) under the bit centre, met by the bit after ~0.4 s",
     "set": {"heat.initial_regions": [
         {"box_mm": [-6, 6, -6, 6, 9.0, 12.6], "temperature_c": -60}]}},
    # outside the library (since version 12): engine effects the library has no candidate for
    {"name": "ool_heat_pulse", "effect": "out_of_library",
     "description": "a 50-ms burst of 0.2 W at the bit from 0.55 s (a chip wedged at the bit): "
                    "a step of the bit's temperature",
     "set": {**terms("heat_pulse"), "heat.heat_pulse.power_w": 0.2,
             "heat.heat_pulse.start_s": 0.55, "heat.heat_pulse.duration_s": 0.05},
     "both_runs": True},
    # Version 14: the same burst at four times the power (40 mJ, a 3.4 mK step). The 0.2-W
    # pulse was not found in versions 12 and 13: its step is within the largest 50-ms change
    # that the beds leave in the nulls' residuals (1.0-1.4 mK), so it tests nothing but
    # detection; this one lies above it and tests the answer "unexplained".
    {"name": "ool_heat_pulse_hi", "effect": "out_of_library",
     "description": "a 50-ms burst of 0.8 W at the bit from 0.55 s: a 3.4 mK step",
     "set": {**terms("heat_pulse"), "heat.heat_pulse.power_w": 0.8,
             "heat.heat_pulse.start_s": 0.55, "heat.heat_pulse.duration_s": 0.05},
     "both_runs": True},
    {"name": "ool_friction_drift", "effect": "out_of_library",
     "description": "the friction coefficient growing as mu0 (1 + t / 1 s) through the run "
                    "(its heat side)",
     "set": {"heat.friction.drift_per_s": 1.0}},
    {"name": "ool_warm_strata", "effect": "out_of_library",
     "description": "soil warming with depth (-180 C at the surface, -120 C below 11 mm): "
                    "a heat input that drifts as the bit goes down",
     "set": {"heat.initial_regions": [
         {"box_mm": [-30, 30, -30, 30, 0, 13.0], "temperature_c": -160},
         {"box_mm": [-30, 30, -30, 30, 0, 11.0], "temperature_c": -120}]}},
]


def set_path(doc, path, value):
    node = doc
    parts = path.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value


def stage_truth():
    base = json.load(open(os.path.join(HERE, "baseline.json")))
    os.makedirs(os.path.join(HERE, "truth"), exist_ok=True)
    for run, changes in RUNS.items():
        doc = json.loads(json.dumps(base))
        doc["name"] = "concealed-benchmark truth run " + run
        doc["description"] = ("truth lanes of the concealed benchmark; NOT read by the diagnosis "
                              "(made by examples/concealed/make_cases.py)")
        for p, v in changes.items():
            set_path(doc, p, v)
        doc["heat"]["lanes"] = [{"name": l["name"], "set": l["set"]} for l in LANES]
        with open(os.path.join(HERE, "truth", "truth_%s.json" % run), "w") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")


def stage_simulate(only=None):
    for run in RUNS:
        if only and run not in only:
            continue
        scen = os.path.join(HERE, "truth", "truth_%s.json" % run)
        out = os.path.join(HERE, "truth", "run_%s.h5" % run)
        subprocess.run([ICEDRILL, "simulate", "-s", scen, "-o", out, "--threads", "1", "--json"],
                       check=True, cwd=ROOT, stdout=open(out + ".json", "w"))


def stage_export():
    for run in RUNS:
        subprocess.run([ICEDRILL, "diagnose", "--export-lanes",
                        os.path.join(HERE, "truth", "run_%s.h5" % run),
                        "-o", os.path.join(HERE, "truth", "lanes_%s" % run)], check=True, cwd=ROOT)


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    return header, {h: [float(r[k]) for r in rows] for k, h in enumerate(header)}


# Thermocouple noise of the recordings. The benchmark's run lasts 1 s and its temperatures
# change by millikelvin, so the noise is scaled to that (a rig's thermocouple would add about
# 0.05 K); what matters for the test is its structure (AR(1) + white, offset, quantisation)
# and its size against the effects (every effect peak >= 4 sd, checked below). Version 2 has
# 0.4 times version 1's sd (2.5e-4 AR + 1.5e-4 white, quantum 1e-4): the weakest effect of the
# shaft sensor (radiation at emissivity 0.5, a 1.3 mK ramp, 0.38 mK rms once the sensor offset
# is removed) was 1.3 noise sd rms there, which bounds the RMSE improvement any diagnosis can
# show below 3.
NOISE = {"phi": 0.8, "ar_sd": 1.0e-4, "white_sd": 0.6e-4, "quantum": 0.4e-4,
         "offset_sd": 2e-3}
# Lanes simulated in the truth runs but not made into cases: at the bit their effect within the
# 1-s run is below 4 noise sd (drive power, contact conductance through G_real, which in 1 s
# only acts between particles, soil c_p) or they have no magnitude to vary (the T-dependent
# property switch). They stay in the runs so that their sizes can be read (truth/lanes_*).
# The friction drift likewise: the frictional heat of the 1-s run is about 0.9 mJ, ~0.04 mK on
# the bit's 11.6 J/K, so even a coefficient doubling within the run stays far below 4 sd.
UNUSED = {"drive_power_lo", "drive_power_hi", "contact_g_lo", "contact_g_hi", "soil_cp_lo",
          "soil_cp_hi", "tdep_properties", "ool_friction_drift"}
SENSORS = ["bit", "element_6"]
# Two noise seeds per (effect, magnitude): one per run. Each version's seeds are new (version 1:
# 11, 21, nulls 101-105, 201-205; version 2: 12, 22, nulls 111-115, 211-215; version 3: 13,
# 23, nulls 121-125, 221-225; version 4: 14, 24, nulls 131-135, 231-235; version 5: 15, 25,
# nulls 141-145, 241-245; version 6: 16, 26, nulls 151-155, 251-255; version 7: 17, 27, nulls
# 161-165, 261-265; version 8: 18, 28, nulls 171-175, 271-275; version 9: 19, 29, nulls
# 181-185, 281-285; version 10: 20, 30, nulls 191-195, 291-295; version 11: 41, 51, nulls
# 301-305, 401-405; version 12: 42, 52, nulls 306-310, 406-410; version 13: 43, 53, nulls
# 311-315, 411-415; version 14: 44, 54, nulls 316-320, 416-420).
NOISE_SEEDS = {"a": [45], "b": [55]}
NULL_SEEDS = {"a": [321, 322, 323, 324, 325], "b": [421, 422, 423, 424, 425]}
T0, T1, DT = 0.005, 1.0, 0.005  # recording times: 200 samples


def noisy(values, rng):
    phi, ar_sd, white_sd, q = NOISE["phi"], NOISE["ar_sd"], NOISE["white_sd"], NOISE["quantum"]
    a = rng.gauss(0.0, ar_sd)
    eta_sd = ar_sd * math.sqrt(1.0 - phi * phi)
    offset = rng.gauss(0.0, NOISE["offset_sd"])
    out = []
    for v in values:
        a = phi * a + rng.gauss(0.0, eta_sd)
        y = v + offset + a + rng.gauss(0.0, white_sd)
        out.append(round(y / q) * q)
    return out, offset


def interp(t, v, at):
    out, k = [], 0
    for x in at:
        while k + 2 < len(t) and t[k + 1] < x:
            k += 1
        w = (x - t[k]) / (t[k + 1] - t[k])
        out.append(v[k] + w * (v[k + 1] - v[k]))
    return out


def stage_recordings():
    cases_dir = os.path.join(HERE, "cases")
    os.makedirs(cases_dir, exist_ok=True)
    for f in os.listdir(cases_dir):
        os.remove(os.path.join(cases_dir, f))
    n = int(round((T1 - T0) / DT)) + 1
    times = [T0 + k * DT for k in range(n)]
    noise_sd = math.sqrt(NOISE["ar_sd"] ** 2 + NOISE["white_sd"] ** 2)
    truth = {"noise": NOISE, "noise_sd_c": noise_sd, "sensors": SENSORS, "cases": []}
    count = 0
    for run in RUNS:
        if not os.path.isdir(os.path.join(HERE, "truth", "lanes_%s" % run)):
            print("no truth/lanes_%s yet: skipped" % run)
            continue
        lanes = {}
        for lane in LANES:
            _, cols = read_csv(os.path.join(HERE, "truth", "lanes_%s" % run, lane["name"] + ".csv"))
            lanes[lane["name"]] = {s: interp(cols["time_s"], cols[s + "_c"], times) for s in SENSORS}
        for lane in LANES:
            if lane["name"] in UNUSED:
                continue
            seeds = NULL_SEEDS[run] if lane["effect"] == "none" else NOISE_SEEDS[run]
            if lane["effect"] == "out_of_library" and not lane.get("both_runs"):
                seeds = seeds[:1] if run == "a" else []
            peaks = {s: max(abs(x - y) for x, y in zip(lanes[lane["name"]][s], lanes["null"][s]))
                     for s in SENSORS}
            peak = max(peaks.values())
            for seed in seeds:
                count += 1
                case = "case%02d" % count  # the name tells the diagnosis nothing
                rng = random.Random(seed * 7919 + count)
                cols, offsets = {}, {}
                for s in SENSORS:
                    cols[s], offsets[s] = noisy(lanes[lane["name"]][s], rng)
                with open(os.path.join(cases_dir, case + ".csv"), "w") as f:
                    f.write("time_s," + ",".join(s + "_c" for s in SENSORS) + ",phase\n")
                    for k, t in enumerate(times):
                        f.write("%.3f,%s,drill\n" % (t, ",".join("%.5f" % cols[s][k] for s in SENSORS)))
                entry = {"case": case, "run": run, "lane": lane["name"], "effect": lane["effect"],
                         "noise_seed": seed, "offsets_c": offsets,
                         "effect_peak_c": peak, "effect_peak_over_noise_sd": peak / noise_sd,
                         "effect_peak_by_sensor_c": peaks,
                         "effect_sensor": max(peaks, key=peaks.get) if peak > 0 else None}
                for key in ("path", "value", "description"):
                    if key in lane:
                        entry[key] = lane[key]
                truth["cases"].append(entry)
    with open(os.path.join(HERE, "truth", "cases.json"), "w") as f:
        json.dump(truth, f, indent=1)
        f.write("\n")
    weak = [c for c in truth["cases"] if c["effect"] != "none" and c["effect_peak_over_noise_sd"] < 4]
    print("%d cases; effect cases with peak < 4 sd: %s" % (count, [(c["case"], c["lane"]) for c in weak]))


if __name__ == "__main__":
    stage = sys.argv[1] if len(sys.argv) > 1 else ""
    if stage == "truth":
        stage_truth()
    elif stage == "simulate":
        stage_simulate(sys.argv[2:])
    elif stage == "export":
        stage_export()
    elif stage == "recordings":
        stage_recordings()
    else:
        print(__doc__)
        sys.exit(2)
