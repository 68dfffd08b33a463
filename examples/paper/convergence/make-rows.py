#!/usr/bin/env python3
"""Writes the scenarios of the convergence table (docs/validation.md, "Convergence table"):
reference.json with one setting changed per row. Each row is run as a campaign of
centre-design.py's four centre lanes (examples/paper/campaign-state/, a state folder per row
whose SCENARIO names convergence/<row>.json), and its 80 s centre temperatures are set beside
the reference's.

Usage: make-rows.py        (writes <row>.json beside this script from ../reference.json)
"""
import copy
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def scale_radii(s, f):
    for z in s["bed"]["zones"]:
        z["radius_min_mm"] = round(z["radius_min_mm"] * f, 6)
        z["radius_max_mm"] = round(z["radius_max_mm"] * f, 6)


def bucket(s, d):
    s["bed"]["bucket_diameter_mm"] = d
    s["bed"]["zones"][-1]["outer_radius_mm"] = d / 2


ROWS = {
    "timestep-0.3": ("mechanical step 0.3 x Rayleigh (the largest the engine accepts; reference 0.2)",
                     lambda s: s["solver"].update(timestep_fraction=0.3)),
    "timestep-0.15": ("mechanical step 0.15 x Rayleigh (reference 0.2)",
                      lambda s: s["solver"].update(timestep_fraction=0.15)),
    "particles-1.25x": ("every particle radius x 1.25 (0.8-1.0 -> 1.0-1.25 mm, 1.2-1.5 -> 1.5-1.875 mm)",
                        lambda s: scale_radii(s, 1.25)),
    "shear-8e7": ("soil shear modulus 8e7 Pa (reference 4e7, the paper's lower bound)",
                  lambda s: s["materials"]["soil"].update(shear_modulus=8e7)),
    "thermal-step-0.5ms": ("thermal step 0.5 ms (reference 1 ms: the default heat.thermal_dt_s)",
                           lambda s: s["heat"].update(thermal_dt_s=0.0005)),
    "bucket-55mm": ("bucket 55 mm across (reference 45 mm; the outer, coarse zone widened)",
                    lambda s: bucket(s, 55)),
    "seed-2": ("bed seed 2 (reference 1): another packing of the same bed",
               lambda s: s["bed"].update(seed=2)),
}


def main():
    ref = json.load(open(os.path.join(HERE, "..", "reference.json")))
    for name, (what, change) in ROWS.items():
        s = copy.deepcopy(ref)
        change(s)
        s["name"] = f"reference, convergence row {name}"
        s["description"] = (f"examples/paper/reference.json with one change, for the convergence "
                            f"table of docs/validation.md: {what}. Written by make-rows.py.")
        with open(os.path.join(HERE, f"{name}.json"), "w") as f:
            json.dump(s, f, indent=2)
            f.write("\n")
        print(f"{name}.json: {what}")


if __name__ == "__main__":
    main()
