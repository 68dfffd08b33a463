#!/usr/bin/env bash
# Makes table4-runs-10-14-exchanged.csv from table4-as-published.csv: the responses (bit and
# sample) of runs 10 and 14 are exchanged, every other cell is copied unchanged. Run 10 is a
# cube point that carries the centre-point values and run 14 a centre point that does not
# (see VALIDATION.md); exchanging them restores a design whose centre replicates agree.
#   bash examples/paper/exchange-runs.sh > examples/paper/table4-runs-10-14-exchanged.csv
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
awk -F, -v OFS=, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; print; next }
  { row[NR] = $0; run[$col["run"]] = NR }
  END {
    a = run[10]; b = run[14]
    split(row[a], ra, ","); split(row[b], rb, ",")
    for (r = 2; r <= NR; ++r) {
      n = split(row[r], f, ",")
      if (r == a || r == b) {
        other = (r == a) ? b : a
        split(row[other], g, ",")
        f[col["bit"]] = g[col["bit"]]; f[col["sample"]] = g[col["sample"]]
      }
      line = f[1]; for (i = 2; i <= n; ++i) line = line OFS f[i]
      print line
    }
  }' "$here/table4-as-published.csv"
