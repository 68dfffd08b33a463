#!/usr/bin/env python3
"""One row of the convergence table (docs/validation.md, "Convergence table"): a row's 80 s
centre-point temperatures set beside the reference campaign's.

Input: the results.csv of a row's campaign (centre-design.py's four lanes: the centre at G_r
40, 64 and 100 MPa and at 3 GPa, eta 0) and the reference, the calibrated CCD's results.csv
(examples/paper/results-gr/, which holds the same four lanes). Both are read the same way:

- the centre's bit and sample temperature at the reference's calibrated G_r* (the quadratic in
  ln G_r through the three grid lanes, as gr-calibrate.py evaluates every CCD row), and the
  G_r* the row itself would calibrate to (where its quadratic crosses the paper's -123.02 C;
  none when outside the grid);
- the same at 3 GPa (the paper's modulus, no interpolation);
- the mechanics, shared by the lanes: mean drill torque, frictional heat, drive work.

Prints one JSON object (row minus reference for each figure; torque also in %). Given the
reference's results.csv for both inputs every difference is zero (a check of the script).

Usage: row-summary.py [--markdown] ROW_RESULTS.csv [REFERENCE_RESULTS.csv] [NAME]
--markdown prints the row of docs/validation.md's convergence table instead (header with
--markdown-header): each temperature as the row's value and its difference in K, G_r* in MPa,
the mechanics as differences in %.
"""
import csv
import importlib.util
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = os.path.dirname(HERE)
sys.path.insert(0, PAPER)
from calibrate import BIT, PAPER_BIT, SAMPLE, key  # noqa: E402

# gr-calibrate.py's interpolation (the quadratic in ln G_r) and its bisection, shared.
_spec = importlib.util.spec_from_file_location("gr_calibrate", os.path.join(PAPER, "gr-calibrate.py"))
_gr = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_gr)
quadratic, crossing = _gr.quadratic, _gr.crossing

def fail(message):
    """Bad input: the message on stderr, exit code 2 (as icedrill's own commands)."""
    print(message.strip(), file=sys.stderr)
    sys.exit(2)


GRID = (4e7, 6.4e7, 1e8)
PAPER_GR = 3e9
MECHANICS = ("mean_torque_nm", "frictional_heat_j", "drive_work_j")


def centre_lanes(path):
    """{G_r: row} of the centre point's eta-0 lanes at the grid and at 3 GPa, or a clear exit."""
    if not os.path.isfile(path):
        fail(f"row-summary.py: {path} not found: give a campaign's results.csv")
    rows = list(csv.DictReader(open(path)))
    need = ("point_type", "eta", "Gr", BIT, SAMPLE) + MECHANICS
    if not rows or any(c not in rows[0] for c in need):
        fail(f"row-summary.py: {path} lacks one of the columns {', '.join(need)}; run the "
                 "campaign with examples/paper/map.json")
    centre = next((r for r in rows if r["point_type"].startswith("center")), None)
    if centre is None:
        fail(f"row-summary.py: {path} has no centre point")
    ck = key(centre)
    lanes = {}
    for r in rows:
        if key(r) == ck and float(r["eta"]) == 0.0:
            lanes.setdefault(float(r["Gr"]), r)
    missing = [g for g in GRID + (PAPER_GR,) if g not in lanes]
    if missing:
        fail(f"row-summary.py: {path} has no centre lane at G_r {missing} Pa (eta 0); run "
                 "the row on centre-design.py's design")
    return lanes


def figures(lanes, gr_star):
    xs = [math.log(g) for g in GRID]
    curve = {col: quadratic([(x, float(lanes[g][col])) for x, g in zip(xs, GRID)])
             for col in (BIT, SAMPLE)}
    own = crossing(curve[BIT], xs[0], xs[-1], PAPER_BIT)
    out = {"bit_c_at_gr_star": curve[BIT](math.log(gr_star)),
           "sample_c_at_gr_star": curve[SAMPLE](math.log(gr_star)),
           "own_gr_star_pa": math.exp(own) if own is not None else None,
           "bit_c_at_3gpa": float(lanes[PAPER_GR][BIT]),
           "sample_c_at_3gpa": float(lanes[PAPER_GR][SAMPLE])}
    for col in MECHANICS:
        out[col] = float(lanes[GRID[1]][col])
    return out


HEADER = ("| row | bit at G_r\\* (°C) | sample at G_r\\* (°C) | own G_r\\* (MPa) | bit at 3 GPa (°C) "
          "| sample at 3 GPa (°C) | torque | frictional heat | drive work |\n"
          "|---|---|---|---|---|---|---|---|---|")


def markdown(result):
    row, d = result["row_figures"], result["row_minus_reference"]

    def temp(k):
        return f"{row[k]:.2f} ({d[k]:+.2f})"

    def pct(k):
        ref = result["reference_figures"][k]
        return f"{100.0 * d[k] / ref:+.1f} %"

    own = row["own_gr_star_pa"]
    cells = [result["row"], temp("bit_c_at_gr_star"), temp("sample_c_at_gr_star"),
             f"{own / 1e6:.1f}" if own is not None else "outside 40-100",
             temp("bit_c_at_3gpa"), temp("sample_c_at_3gpa"), pct("mean_torque_nm"),
             pct("frictional_heat_j"), pct("drive_work_j")]
    return "| " + " | ".join(cells) + " |"


def main(row_path, ref_path, name, as_markdown=False):
    ref_lanes = centre_lanes(ref_path)
    # The reference's G_r*: where its own centre quadratic crosses the paper's bit value.
    xs = [math.log(g) for g in GRID]
    x_star = crossing(quadratic([(x, float(ref_lanes[g][BIT])) for x, g in zip(xs, GRID)]),
                      xs[0], xs[-1], PAPER_BIT)
    if x_star is None:
        fail(f"row-summary.py: the reference {ref_path} does not cross {PAPER_BIT} C "
                 "inside its grid")
    gr_star = math.exp(x_star)
    row, ref = figures(centre_lanes(row_path), gr_star), figures(ref_lanes, gr_star)
    diff = {k: (row[k] - ref[k]) if row[k] is not None and ref[k] is not None else None
            for k in row}
    diff["mean_torque_percent"] = 100.0 * (row["mean_torque_nm"] / ref["mean_torque_nm"] - 1.0)
    result = {"row": name, "gr_star_pa": gr_star, "row_figures": row,
              "reference_figures": ref, "row_minus_reference": diff}
    print(markdown(result) if as_markdown else json.dumps(result, indent=1))


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--markdown-header"]:
        print(HEADER)
        sys.exit(0)
    as_markdown = args[:1] == ["--markdown"]
    if as_markdown:
        args = args[1:]
    if not 1 <= len(args) <= 3 or args[0].startswith("-"):
        fail(__doc__)
    main(args[0], args[1] if len(args) > 1 else os.path.join(PAPER, "results-gr", "results.csv"),
         args[2] if len(args) > 2 else os.path.basename(os.path.dirname(
             os.path.abspath(args[0]))), as_markdown)
