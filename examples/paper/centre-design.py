#!/usr/bin/env python3
"""The centre point of the reference CCD alone, for the convergence rows (docs/validation.md,
"Convergence table"): at the three drill-contact moduli of gr-design.py's grid (40, 64 and
100 MPa; gr-calibrate.py's G_r* lies between them) and at the paper's 3 GPa, eta = 0.
Four lanes of one mechanical run.

Usage: centre-design.py design.csv > design-calibration.csv
"""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibrate import design_writer  # noqa: E402

GR = [4e7, 6.4e7, 1e8, 3e9]


def main(path):
    rows = list(csv.DictReader(open(path)))
    centre = next((r for r in rows if r.get("point_type", "").startswith("center")), None)
    if centre is None:
        sys.exit(f"centre-design.py: {path} has no centre point; write it with 'icedrill design "
                 "ccd --factors examples/paper/factors.json --alpha rotatable --center 6'")
    out = design_writer(rows)
    for order, gr in enumerate(GR, start=1):
        out.writerow({**centre, "run_order": order, "eta": 0.0, "Gr": gr})


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
