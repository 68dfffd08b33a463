#!/usr/bin/env python3
"""Calibrates the reference CCD campaign on the paper's centre point and compares it with
Table 4 (docs/validation.md).

Input: the results.csv of `icedrill campaign` run on the design of calibration-design.py
(every CCD row at eta = 0 and eta = ETA1, the centre also at four lower Gr).

1. The centre point's bit temperature at 80 s is affine in eta (linear heat model with
   constant properties; test ThermalRun.TemperaturesAreAffineInTheBitSourceEfficiency):
   eta* = ETA1 (T_paper - T(0)) / (T(ETA1) - T(0)) puts it on the paper's -123.02 C.
2. If 0 <= eta* <= 1, every CCD row's bit and sample temperatures at eta* follow from its two
   rows exactly; they are written, one row per CCD run, to results-calibrated.csv (the
   campaign's columns, eta set to eta*), ready for `icedrill fit`.
   Otherwise (the bit is warmer than the paper's already at eta = 0) the Gr rows give, by
   interpolation in log Gr, the real shear modulus that matches instead; the CCD is written
   at eta = 0 and the report says so.
3. RMSE over the 30 runs against Table 4 with runs 10 and 14 exchanged, bit and sample,
   rows matched by their factor values.

Usage: calibrate.py results.csv table4-runs-10-14-exchanged.csv out-dir
"""
import csv
import json
import math
import os
import sys

PAPER_BIT = -123.02
FACTORS = ("Kp", "Cp", "Kg", "Cg")
BIT, SAMPLE = "bit_c@80s", "sample_c@80s"


def key(row):
    return tuple(round(float(row[f]), 9) for f in FACTORS)


def read_ccd(path, script):
    """The 30-run CCD of `icedrill design ccd` (a design script's input), or a clear exit."""
    if not os.path.isfile(path):
        sys.exit(f"{script}: {path} not found; write it with 'icedrill design ccd --factors "
                 "examples/paper/factors.json --alpha rotatable --center 6 -o design.csv'")
    rows = list(csv.DictReader(open(path)))
    if len(rows) != 30 or not all(k in rows[0] for k in FACTORS):
        sys.exit(f"{script}: {path} is not the 30-run Kp/Cp/Kg/Cg CCD; write it with 'icedrill "
                 "design ccd --factors examples/paper/factors.json --alpha rotatable --center 6'")
    return rows


def design_writer(rows):
    """A CSV writer on stdout for the design's columns plus eta and Gr, header written."""
    out = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()) + ["eta", "Gr"],
                         lineterminator="\n")
    out.writeheader()
    return out


def read_results(results, script, design_script):
    """A campaign's results.csv with the columns the calibration needs, or a clear exit."""
    if not os.path.isfile(results):
        sys.exit(f"{script}: {results} not found: give the campaign's results.csv")
    rows = list(csv.DictReader(open(results)))
    for col in FACTORS + ("eta", "Gr", "point_type", BIT, SAMPLE):
        if not rows or col not in rows[0]:
            sys.exit(f"{script}: {results} has no column {col}; run the campaign on the design "
                     f"of {design_script} with examples/paper/map.json")
    return rows


def main(results, table4, out_dir):
    rows = read_results(results, "calibrate.py", "calibration-design.py")
    gr0 = max(float(r["Gr"]) for r in rows)
    ccd = [r for r in rows if r["point_type"] != "calibration" and float(r["Gr"]) == gr0]
    etas = sorted({float(r["eta"]) for r in ccd})
    if len(etas) != 2 or etas[0] != 0.0:
        sys.exit("calibrate.py: expected every CCD row at eta = 0 and at one eta > 0")
    eta1 = etas[1]
    at = {e: {} for e in etas}
    order = {}
    for r in ccd:
        at[float(r["eta"])].setdefault(key(r), r)
        if float(r["eta"]) == 0.0:
            order.setdefault(key(r), []).append(r)
    centre = next(r for r in ccd if r["point_type"].startswith("center"))
    b0 = float(at[0.0][key(centre)][BIT])
    b1 = float(at[eta1][key(centre)][BIT])
    if not (math.isfinite(b0) and math.isfinite(b1)):
        sys.exit(f"calibrate.py: the centre point's bit temperature is not a number ({b0}, {b1})")
    # No drive power (the drill never loaded) leaves the bit deaf to eta: nothing to solve.
    # (calibration.json then says eta_star null: strict JSON has no Infinity.)
    eta_star = eta1 * (PAPER_BIT - b0) / (b1 - b0) if b1 != b0 else None
    report = {"centre_bit_c_at_eta0": b0, "centre_bit_c_at_eta1": b1, "eta1": eta1,
              "eta_star": eta_star}
    calibrated = eta_star is not None and 0.0 <= eta_star <= 1.0
    use = eta_star if calibrated else 0.0
    if not calibrated:
        cal = sorted((float(r["Gr"]), float(r[BIT])) for r in rows
                     if r["point_type"] == "calibration")
        cal.append((gr0, b0))
        cal.sort()
        gr_star = None
        for (g1, t1), (g2, t2) in zip(cal, cal[1:]):
            if (t1 - PAPER_BIT) * (t2 - PAPER_BIT) <= 0 and t1 != t2:
                w = (PAPER_BIT - t1) / (t2 - t1)
                gr_star = math.exp(math.log(g1) + w * (math.log(g2) - math.log(g1)))
        report["gr_rows"] = cal
        report["gr_star"] = gr_star
    report["calibrated_by"] = "eta" if calibrated else ("Gr" if report.get("gr_star") else None)
    # The 30 CCD rows at eta = use.
    os.makedirs(out_dir, exist_ok=True)
    fields = list(ccd[0].keys())
    out_rows = []
    for r in ccd:
        if float(r["eta"]) != 0.0:
            continue
        r1 = at[eta1][key(r)]
        o = dict(r)
        for col in (BIT, SAMPLE):
            t0, t1 = float(r[col]), float(r1[col])
            o[col] = "%.10g" % (t0 + (use / eta1) * (t1 - t0))
        o["eta"] = "%.10g" % use
        out_rows.append(o)
    write_calibrated(out_dir, fields, out_rows, table4, report)


def write_calibrated(out_dir, fields, out_rows, table4, report):
    """Writes the 30 calibrated CCD rows to results-calibrated.csv, adds the RMSE and mean
    difference against Table 4 (rows matched by their factor values) to the report and writes
    it to calibration.json."""
    with open(os.path.join(out_dir, "results-calibrated.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(out_rows)
    sim = {key(o): o for o in out_rows}
    paper = list(csv.DictReader(open(table4)))
    err = {"bit": [], "sample": []}
    for p in paper:
        s = sim[key(p)]
        err["bit"].append(float(s[BIT]) - float(p["bit"]))
        err["sample"].append(float(s[SAMPLE]) - float(p["sample"]))
    for k, e in err.items():
        report[f"rmse_{k}_c"] = math.sqrt(sum(x * x for x in e) / len(e))
        report[f"mean_difference_{k}_c"] = sum(e) / len(e)
    report["runs_compared"] = len(paper)
    json.dump(report, open(os.path.join(out_dir, "calibration.json"), "w"), indent=1)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
