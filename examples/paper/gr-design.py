#!/usr/bin/env python3
"""The reference CCD at the calibrated drill-contact modulus, as one campaign (docs/validation.md).

The first reference campaign (calibration-design.py) found that eta cannot calibrate the bit
(the model's bit is warmer than the paper's already at eta = 0) and that the real shear modulus
of the drill-contact area correction can: G_r* ~ 64 MPa on the centre point's bit. Unlike eta,
G_r enters the heat model non-linearly (the drill-contact radius scales as G_r^(-1/3)), so two
lanes do not give the 30 runs at any G_r exactly. This design therefore runs every CCD row at
three moduli that bracket G_r*, and the centre point at two more:

  every CCD row  at G_r = 40, 64 and 100 MPa          (25 distinct rows x 3 = 75 lanes)
  the centre     also at G_r = 50 and 80 MPa           (2 lanes: calibration curve, checks)
                 and at the paper's model, G_r = 3 GPa, eta 0 and 0.5 (2 lanes: the centre point
                 of docs/validation.md, and eta's reach on the bit)

gr-calibrate.py finds G_r* on the centre's five moduli and evaluates each CCD row at G_r* by
quadratic interpolation in log G_r through its own three lanes; the centre's extra lanes
measure that interpolation's error (leave-one-out). eta stays 0 (the paper's model).

Usage: gr-design.py design.csv > design-calibration.csv
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibrate import design_writer, read_ccd  # noqa: E402

GR_GRID = [4e7, 6.4e7, 1e8]
GR_CENTRE_EXTRA = [(5e7, 0.0), (8e7, 0.0), (3e9, 0.0), (3e9, 0.5)]  # (Gr, eta)


def main(path):
    rows = read_ccd(path, "gr-design.py")
    out = design_writer(rows)
    order = 0
    for gr in GR_GRID:
        for r in rows:
            order += 1
            out.writerow({**r, "run_order": order, "eta": 0.0, "Gr": gr})
    centre = next(r for r in rows if r["point_type"].startswith("center"))
    for gr, eta in GR_CENTRE_EXTRA:
        order += 1
        out.writerow({**centre, "run_order": order, "point_type": "calibration",
                      "std_order": 0, "eta": eta, "Gr": gr})


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
