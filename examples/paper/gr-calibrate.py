#!/usr/bin/env python3
"""Calibrates the reference CCD on the drill-contact modulus G_r and compares it with Table 4
(docs/validation.md, "The calibrated CCD").

Input: the results.csv of `icedrill campaign` run on the design of gr-design.py (every CCD row
at G_r = 40, 64 and 100 MPa; the centre also at 50 and 80 MPa, and at the paper's 3 GPa with
eta 0 and 0.5; eta = 0 elsewhere).

1. The centre point's bit temperature at 80 s as a function of x = ln G_r: the quadratic
   through its three grid lanes. G_r* is where it crosses the paper's -123.02 C (bisection
   inside the grid; outside it the script stops and says which way the grid must move).
2. Every CCD row's bit and sample temperature at G_r*: the quadratic in ln G_r through that
   row's own three lanes, evaluated at ln G_r*. Written, one row per CCD run (the campaign's
   columns, Gr set to G_r*), to results-calibrated.csv, ready for `icedrill fit`.
3. The interpolation's error, measured: the centre's quadratic at 50 and 80 MPa against the
   lanes simulated there (bit and sample), and G_r* found again from all five centre lanes by
   piecewise-linear interpolation in ln G_r.
4. RMSE and mean difference over the 30 runs against Table 4 with runs 10 and 14 exchanged
   (calibrate.py's comparison), into calibration.json.

Usage: gr-calibrate.py results.csv table4-runs-10-14-exchanged.csv out-dir
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibrate import BIT, PAPER_BIT, SAMPLE, key, read_results, write_calibrated  # noqa: E402


def quadratic(points):
    """The quadratic through three (x, y) points, as a function of x (Lagrange form)."""
    (x0, y0), (x1, y1), (x2, y2) = points

    def f(x):
        return (y0 * (x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2))
                + y1 * (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2))
                + y2 * (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1)))
    return f


def crossing(f, lo, hi, target):
    """x in [lo, hi] with f(x) = target, by bisection; None if f - target keeps its sign."""
    a, b = f(lo) - target, f(hi) - target
    if a * b > 0:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        m = f(mid) - target
        if a * m <= 0:
            hi = mid
        else:
            lo, a = mid, m
    return 0.5 * (lo + hi)


def main(results, table4, out_dir):
    rows = read_results(results, "gr-calibrate.py", "gr-design.py")
    ccd = [r for r in rows if r["point_type"] != "calibration"]
    grid = sorted({float(r["Gr"]) for r in ccd})
    if len(grid) != 3:
        sys.exit(f"gr-calibrate.py: expected every CCD row at three values of Gr, found {grid}")
    xs = [math.log(g) for g in grid]
    lanes = {}  # (factor key, Gr) -> row
    for r in ccd:
        lanes.setdefault((key(r), float(r["Gr"])), r)

    def curve(k, col):
        return quadratic([(x, float(lanes[(k, g)][col])) for x, g in zip(xs, grid)])

    centre = next(r for r in ccd if r["point_type"].startswith("center"))
    ck = key(centre)
    x_star = crossing(curve(ck, BIT), xs[0], xs[-1], PAPER_BIT)
    centre_bits = [float(lanes[(ck, g)][BIT]) for g in grid]
    if x_star is None:
        way = "lower" if min(centre_bits) > PAPER_BIT else "higher"
        sys.exit(f"gr-calibrate.py: the centre bit at Gr {grid} is {centre_bits} C: "
                 f"{PAPER_BIT} C is outside the grid; move the grid to {way} Gr")
    gr_star = math.exp(x_star)
    report = {"calibrated_by": "Gr", "gr_star": gr_star, "gr_grid": grid,
              "centre_bit_c_on_grid": centre_bits}
    # The interpolation's error at the centre's extra lanes.
    extra = sorted(((float(r["Gr"]), r) for r in rows if r["point_type"] == "calibration"),
                   key=lambda e: (e[0], float(e[1]["eta"])))
    report["centre_outside_grid"] = [
        {"gr": g, "eta": float(r["eta"]), "bit_c": float(r[BIT]), "sample_c": float(r[SAMPLE])}
        for g, r in extra if not grid[0] <= g <= grid[-1] or float(r["eta"]) != 0.0]
    extra = [(g, r) for g, r in extra if grid[0] <= g <= grid[-1] and float(r["eta"]) == 0.0]
    checks = []
    for g, r in extra:
        entry = {"gr": g}
        for col, name in ((BIT, "bit"), (SAMPLE, "sample")):
            entry[f"{name}_simulated_c"] = float(r[col])
            entry[f"{name}_interpolated_c"] = curve(ck, col)(math.log(g))
            entry[f"{name}_error_k"] = entry[f"{name}_interpolated_c"] - float(r[col])
        checks.append(entry)
    report["interpolation_checks"] = checks
    five = sorted([(g, float(lanes[(ck, g)][BIT])) for g in grid] +
                  [(g, float(r[BIT])) for g, r in extra])
    gr_linear = None
    for (g1, t1), (g2, t2) in zip(five, five[1:]):
        if (t1 - PAPER_BIT) * (t2 - PAPER_BIT) <= 0 and t1 != t2:
            w = (PAPER_BIT - t1) / (t2 - t1)
            gr_linear = math.exp(math.log(g1) + w * (math.log(g2) - math.log(g1)))
    report["gr_star_piecewise_linear_five_lanes"] = gr_linear
    # The 30 CCD rows at G_r*.
    os.makedirs(out_dir, exist_ok=True)
    mid = grid[1]
    out_rows = []
    for r in ccd:
        if float(r["Gr"]) != mid:
            continue
        o = dict(r)
        for col in (BIT, SAMPLE):
            o[col] = "%.10g" % curve(key(r), col)(x_star)
        o["Gr"] = "%.10g" % gr_star
        out_rows.append(o)
    report["centre_sample_c_at_gr_star"] = curve(ck, SAMPLE)(x_star)
    write_calibrated(out_dir, list(ccd[0].keys()), out_rows, table4, report)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
