#!/usr/bin/env bash
# Scores `icedrill diagnose` on the concealed-effect benchmark (docs/diagnose.md).
#
#   examples/concealed/score.sh            # from the repository root, after building icedrill
#
# Every case in cases/ is diagnosed against baseline.json; the diagnosis reads only the
# recording and the baseline scenario. The mechanical run of the baseline is made once and
# stored (--run $OUT/baseline.trace), so the cases share it. Only the scoring step at the end
# reads truth/cases.json. The diagnosis simulates the baseline on REALISATIONS other bed seeds
# too (default 10; their mechanical runs are stored beside the baseline's as
# baseline.trace.realisation-K and shared as well), so that the packing randomness is part of
# its noise model (docs/diagnose.md, "Bed realisation"); REALISATIONS=0 scores without. Every
# second member runs at STEP_SCALE times the baseline's timestep (default 0.75, since version 7;
# 1 as before), so that the members' spread holds the discretisation's share of the model error.
# Environment: ICEDRILL (binary), OUT (work folder), THREADS (for the mechanical runs), CASES (a
# subset, e.g. "case01 case07"), REALISATIONS, STEP_SCALE, SCORE_ONLY=1, DIAGNOSE_FLAGS (more
# diagnose options, e.g. "--linear-timing --no-bed-null" for session 13's diagnosis).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
icedrill="${ICEDRILL:-$root/build/bin/icedrill}"
out="${OUT:-${TMPDIR:-/tmp}/icedrill-concealed}"
threads="${THREADS:-1}"
realisations="${REALISATIONS:-10}"
step_scale="${STEP_SCALE:-0.75}"
mkdir -p "$out"

cases="${CASES:-$(cd "$here/cases" && ls *.csv | sed 's/\.csv$//')}"
# SCORE_ONLY=1: score the diagnoses already in $OUT without running them again.
for c in $cases; do
  [ "${SCORE_ONLY:-0}" = 1 ] && continue
  start=$(date +%s%N)
  if ! "$icedrill" diagnose --recording "$here/cases/$c.csv" --scenario "$here/baseline.json" \
      --run "$out/baseline.trace" --realisations "$realisations" --threads "$threads" \
      --realisation-step-scale "$step_scale" ${DIAGNOSE_FLAGS:-} \
      -o "$out/$c" --json \
      > "$out/$c.json" 2> "$out/$c.err"; then
    echo "$c: icedrill diagnose failed: $(tail -1 "$out/$c.err")" >&2
  fi
  end=$(date +%s%N)
  echo "$c $(( (end - start) / 1000000 )) ms" >> "$out/times.txt"
done

python3 - "$here/truth/cases.json" "$out" $cases <<'EOF'
import json, math, os, sys
truth = json.load(open(sys.argv[1]))
out = sys.argv[2]
wanted = set(sys.argv[3:])
cases = [c for c in truth["cases"] if c["case"] in wanted]

def load(case):
    p = os.path.join(out, case + ".json")
    try:
        return json.load(open(p))
    except (OSError, ValueError):
        return None

rows = []
named_ok = effects = nulls = false_alarms = ool = ool_ok = covered = 0
min_ratio = math.inf
for c in cases:
    d = load(c["case"])
    eff = c["effect"]
    verdict = d["verdict"] if d else "FAILED"
    named = (d.get("named") or "-") if d else "-"
    members = d.get("members", []) if d else []
    est = "-"
    rmse_b = rmse_a = ratio = float("nan")
    if d and d.get("candidates"):
        best = d["candidates"][0]
        base = d["baseline"]["rmse_c"]
        # RMSE on the sensor where the hidden effect is largest (known to the scoring only);
        # for nulls the sensor with the largest baseline RMSE.
        s = c.get("effect_sensor") or max(base, key=base.get)
        rmse_b = base[s]
        if best.get("supported") and "fit" in best:
            rmse_a = best["fit"]["rmse_c"][s]
            ratio = rmse_b / max(rmse_a, 1e-12)
    if eff == "none":
        nulls += 1
        ok = verdict == "no_significant_missing_physics"
        false_alarms += 0 if ok else 1
        mark = "ok" if ok else "FALSE ALARM"
    elif eff == "out_of_library":
        ool += 1
        poor_holdout = d is not None and d.get("holdout", {}).get("done") and not d["holdout"]["ok"]
        ok = verdict == "unexplained" or (verdict == "missing_physics" and poor_holdout)
        ool_ok += 1 if ok else 0
        mark = "ok" if ok else ("MISSED (nothing found)" if verdict == "no_significant_missing_physics"
                                else "CONFIDENT WRONG NAME")
    else:
        effects += 1
        ok = verdict == "missing_physics" and (named == eff or eff in members)
        named_ok += 1 if ok else 0
        mark = "ok" if ok else "WRONG"
        if "path" in c and d:
            for cand in d["candidates"]:
                if cand["name"] != eff or not cand.get("supported"):
                    continue
                for e in cand.get("estimates", []):
                    if e["path"] == c["path"]:
                        lo, hi = e["ci95"]
                        inside = lo <= c["value"] <= hi
                        covered += 1 if (inside and ok) else 0
                        est = "%.4g [%.4g, %.4g] vs %.4g%s" % (e["value"], lo, hi, c["value"],
                                                               "" if inside else " (outside)")
        elif eff == "temperature_dependent_properties" and ok:
            covered += 1
            est = "(switch)"
        if not math.isnan(ratio):
            min_ratio = min(min_ratio, ratio)
        else:
            min_ratio = 0.0
    rows.append((c["case"], c["run"], c["lane"], eff, verdict, named, est,
                 "%.2e" % rmse_b, "%.2e" % rmse_a, "%.1f" % ratio if not math.isnan(ratio) else "-", mark))

hdr = ("case", "run", "truth lane", "true effect", "verdict", "named", "estimate [95%] vs truth",
       "rmse before", "rmse after", "ratio", "")
widths = [max(len(str(r[k])) for r in rows + [hdr]) for k in range(len(hdr))]
for r in [hdr] + rows:
    print("  ".join(str(v).ljust(w) for v, w in zip(r, widths)))
print("named_correctly=%d/%d null_false_alarms=%d/%d out_of_library_ok=%d/%d coverage=%d/%d "
      "min_rmse_improvement=%.2f" % (named_ok, effects, false_alarms, nulls, ool_ok, ool, covered,
                                     effects, min_ratio if min_ratio != math.inf else 0.0))
EOF
