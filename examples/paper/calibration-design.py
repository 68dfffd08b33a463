#!/usr/bin/env python3
"""The reference CCD as one campaign with the calibration lanes (docs/validation.md).

Reads the 30-run CCD that `icedrill design ccd` writes and writes a design for
`icedrill campaign --map examples/paper/map.json` with two more columns:

  eta  the bit source's share of the drive power (heat.bit_source.efficiency);
  Gr   the real shear modulus of the drill-contact area correction
       (heat.drill_conduction.real_shear_modulus, default 3e9 Pa).

Every CCD row appears twice, at eta = 0 (the paper's model) and at eta = ETA1. With constant
properties the heat model is linear in its sources (conductances come from the mechanics,
which the thermal lanes do not change), so a lane's 80 s temperatures are affine in eta and
the two rows give every row's temperatures at any eta exactly: calibrate.py finds the eta
that puts the centre point's bit on the paper's -123.02 C and evaluates all 30 rows there.
If the model's bit is already warmer than that at eta = 0, eta cannot lower it; the centre
point is also run at four lower values of Gr (a larger drill-contact area: more heat drawn
from the bit into the cold soil) so that calibrate.py can report the Gr that matches instead.

Usage: calibration-design.py design.csv > design-calibration.csv
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibrate import design_writer, read_ccd  # noqa: E402

ETA1 = 0.5
GR_DEFAULT = 3e9
GR_CENTRE = [1e9, 3e8, 1e8, 4e7]


def main(path):
    rows = read_ccd(path, "calibration-design.py")
    out = design_writer(rows)
    order = 0
    for eta in (0.0, ETA1):
        for r in rows:
            order += 1
            out.writerow({**r, "run_order": order, "eta": eta, "Gr": GR_DEFAULT})
    centre = next(r for r in rows if r["point_type"].startswith("center"))
    for gr in GR_CENTRE:
        order += 1
        out.writerow({**centre, "run_order": order, "point_type": "calibration",
                      "std_order": 0, "eta": 0.0, "Gr": gr})


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
