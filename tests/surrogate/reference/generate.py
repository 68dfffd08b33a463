#!/usr/bin/python3
"""Reference outputs from statsmodels for the surrogate library's agreement test.

Generates 60 random designs and responses (random points, central composite designs with
replicated centres, and 2^k factorials with centre points and a curvature indicator), fits
each with statsmodels OLS and stores coefficients, standard errors, 95 % confidence
intervals, Type I and Type III ANOVA, hat values, studentised residuals, Cook's distance,
DFFITS, PRESS and mean/observation intervals at new points in statsmodels_reference.json.
The C++ test (tests/surrogate/statsmodels_agreement_test.cpp) reads that file and needs no
Python. Run with the Debian python (statsmodels 0.13):

    /usr/bin/python3 tests/surrogate/reference/generate.py

The model columns are computed here, from the term names the C++ side parses, so that a
difference in how a term is evaluated shows up as a disagreement.
"""
import itertools
import json
import os

import numpy as np
import pandas as pd
import statsmodels
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm

rng = np.random.default_rng(20261213)
HERE = os.path.dirname(os.path.abspath(__file__))


def term_value(term, x):
    """Value of a term name ('x1:x2', 'x1^2', 'Curvature') at coded points x (n x k)."""
    if term == "Curvature":
        return np.all(np.abs(x) < 1e-9, axis=1).astype(float)
    v = np.ones(x.shape[0])
    for part in term.split(":"):
        name, _, power = part.partition("^")
        v = v * x[:, int(name[1:]) - 1] ** (int(power) if power else 1)
    return v


def order_terms(order, k):
    names = [f"x{j + 1}" for j in range(k)]
    terms = list(names) if order != "mean" else []
    if order in ("2fi", "quadratic"):
        terms += [f"{a}:{b}" for a, b in itertools.combinations(names, 2)]
    if order == "quadratic":
        terms += [f"{a}^2" for a in names]
    return terms


def ccd(k, centres):
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=k)))
    alpha = (2 ** k) ** 0.25
    axial = np.vstack([s * alpha * np.eye(k)[j] for j in range(k) for s in (-1, 1)])
    return np.vstack([cube, axial, np.zeros((centres, k))])


def dataset(i):
    kind = ["random", "random", "ccd", "factorial"][i % 4]
    k = int(rng.integers(2, 5))
    if kind == "random":
        order = ["linear", "2fi", "quadratic", "subset"][int(rng.integers(0, 4))]
        terms = order_terms("quadratic" if order == "subset" else order, k)
        if order == "subset":
            keep = rng.random(len(terms)) < 0.6
            keep[0] = True
            terms = [t for t, kp in zip(terms, keep) if kp]
            rng.shuffle(terms)  # Type I depends on order: test a non-canonical one
        n = len(terms) + 1 + int(rng.integers(3, 16))
        x = rng.uniform(-1.5, 1.5, size=(n, k))
    elif kind == "ccd":
        terms = order_terms("quadratic", k)
        x = ccd(k, int(rng.integers(3, 7)))
    else:
        # 2FI on a 2^2 factorial would fit the cube points exactly (leverage 1): k >= 3 only.
        base = "linear" if (k == 2 or rng.random() < 0.5) else "2fi"
        terms = order_terms(base, k) + ["Curvature"]
        x = np.vstack([np.array(list(itertools.product([-1.0, 1.0], repeat=k))),
                       np.zeros((int(rng.integers(3, 6)), k))])
    n = x.shape[0]
    cols = np.column_stack([term_value(t, x) for t in terms])
    beta = rng.normal(0, 5, size=len(terms))
    sigma = rng.uniform(0.1, 3.0)
    y = 50 + cols @ beta + rng.normal(0, sigma, size=n)
    df = pd.DataFrame(cols, columns=[f"t{j}" for j in range(len(terms))])
    df["y"] = y
    formula = "y ~ " + " + ".join(df.columns[:-1])
    fit = smf.ols(formula, data=df).fit()
    infl = fit.get_influence()
    a1 = anova_lm(fit, typ=1)
    a3 = anova_lm(fit, typ=3)
    labels = ["Intercept"] + terms

    def anova_rows(table):
        rows = []
        for idx, row in table.iterrows():
            name = labels[int(idx[1:]) + 1] if idx.startswith("t") else idx
            rows.append({"source": name, "ss": row["sum_sq"], "df": row["df"],
                         "f": None if np.isnan(row["F"]) else row["F"],
                         "p": None if np.isnan(row["PR(>F)"]) else row["PR(>F)"]})
        return rows

    ci = fit.conf_int(0.05)
    xp = rng.uniform(-1.2, 1.2, size=(3, k))
    xp[0] = 0.0
    pcols = np.column_stack([term_value(t, xp) for t in terms])
    pdf = pd.DataFrame(pcols, columns=df.columns[:-1])
    frame = fit.get_prediction(pdf).summary_frame(alpha=0.05)
    return {
        "kind": kind, "k": k, "formula": " + ".join(terms) if terms else "mean",
        "terms": labels, "x": x.tolist(), "y": y.tolist(),
        "params": fit.params.tolist(), "bse": fit.bse.tolist(),
        "ci_low": ci[0].tolist(), "ci_high": ci[1].tolist(),
        "tvalues": fit.tvalues.tolist(), "pvalues": fit.pvalues.tolist(),
        "ssr": fit.ssr, "df_resid": fit.df_resid, "rsquared": fit.rsquared,
        "rsquared_adj": fit.rsquared_adj, "llf": fit.llf, "bic_sm": fit.bic,
        "anova_type1": anova_rows(a1), "anova_type3": anova_rows(a3),
        "hat": infl.hat_matrix_diag.tolist(),
        "student_internal": infl.resid_studentized_internal.tolist(),
        "student_external": infl.resid_studentized_external.tolist(),
        "cooks_d": infl.cooks_distance[0].tolist(),
        "dffits": infl.dffits[0].tolist(),
        "press": float(infl.ess_press),
        "predict_at": xp.tolist(),
        "mean": frame["mean"].tolist(), "mean_se": frame["mean_se"].tolist(),
        "mean_ci_low": frame["mean_ci_lower"].tolist(),
        "mean_ci_high": frame["mean_ci_upper"].tolist(),
        "obs_ci_low": frame["obs_ci_lower"].tolist(),
        "obs_ci_high": frame["obs_ci_upper"].tolist(),
    }


def main():
    data = {"generator": "tests/surrogate/reference/generate.py",
            "statsmodels": statsmodels.__version__, "numpy": np.__version__,
            "datasets": [dataset(i) for i in range(60)]}
    with open(os.path.join(HERE, "statsmodels_reference.json"), "w") as f:
        json.dump(data, f, indent=1, allow_nan=False)
        f.write("\n")


if __name__ == "__main__":
    main()
