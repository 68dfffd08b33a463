// Agreement with an independent implementation: statsmodels 0.13 OLS on 60 generated designs
// and responses (reference/generate.py wrote reference/statsmodels_reference.json; this test
// needs no Python). Coefficients, SE, CI, t, p, Type I and III ANOVA, hat values,
// studentised residuals, Cook's D, DFFITS, PRESS and mean/observation intervals.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "icedrill/core/json_io.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/response_surface.h"
#include "support/cli.h"
#include "test_data.h"

namespace icedrill::surrogate {
namespace {

// Relative tolerance 1e-8 (the brief's). Near zero a relative test is meaningless: both
// implementations carry rounding errors of order ε·cond(X)·(size of the data), not of the
// quantity, so each comparison names the scale of its family — max|y| for coefficients,
// standard errors, intervals and predictions; the corrected total SS for sums of squares;
// 1 for unitless quantities (F, t, p, leverages, studentised residuals, Cook's D, DFFITS) —
// and allows 1e-8 of that scale: |a − b| ≤ 1e-8 · max(|b|, scale).
constexpr double kRel = 1e-8;

struct Checker {
  int failures = 0;
  int checks = 0;
  void operator()(double ours, const core::Json& ref, double scale, const std::string& what) {
    ++checks;
    if (ref.is_null()) {
      EXPECT_FALSE(std::isfinite(ours)) << what << ": statsmodels gives none, we give " << ours;
      return;
    }
    const double b = ref.get<double>();
    const double tol = kRel * std::max(std::abs(b), scale);
    if (!(std::abs(ours - b) <= tol)) {
      ++failures;
      ADD_FAILURE() << what << ": ours " << ours << ", statsmodels " << b << ", |diff| "
                    << std::abs(ours - b) << " > " << tol;
    }
  }
};

core::Json reference() {
  static const core::Json doc = core::read_json_file(
      testing::source_path("tests/surrogate/reference/statsmodels_reference.json"));
  return doc;
}

TEST(StatsmodelsAgreement, SixtyDesigns) {
  const core::Json doc = reference();
  const auto& sets = doc.at("datasets");
  ASSERT_GE(sets.size(), 50u);
  Checker check;
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const auto& ds = sets[s];
    const std::string tag = std::string("dataset ") + std::to_string(s) + " (" +
                            ds.at("kind").get<std::string>() + ", " +
                            ds.at("formula").get<std::string>() + ")";
    const int k = ds.at("k").get<int>();
    std::vector<std::string> names;
    for (int j = 0; j < k; ++j) names.push_back(std::string(1, 'x') + std::to_string(j + 1));
    RsmData d = testdata::coded_data(ds.at("x").get<std::vector<std::vector<double>>>(),
                                     ds.at("y").get<std::vector<double>>(), names);
    ResponseSurfaceFit fit(d, parse_model(ds.at("formula").get<std::string>(), names, tag));
    ASSERT_EQ(fit.term_names(), ds.at("terms").get<std::vector<std::string>>()) << tag;
    const double ys = d.y.cwiseAbs().maxCoeff();
    const auto stats = fit.statistics();
    const double sst = stats.sst;

    const auto coefs = fit.coefficients(0.95);
    for (std::size_t j = 0; j < coefs.size(); ++j) {
      const std::string w = tag + " " + coefs[j].term;
      check(coefs[j].estimate, ds["params"][j], ys, w + " estimate");
      check(coefs[j].se, ds["bse"][j], ys, w + " se");
      check(coefs[j].ci_low, ds["ci_low"][j], ys, w + " ci_low");
      check(coefs[j].ci_high, ds["ci_high"][j], ys, w + " ci_high");
      check(coefs[j].t, ds["tvalues"][j], 1.0, w + " t");
      check(coefs[j].p, ds["pvalues"][j], 1.0, w + " p");
    }
    check(stats.sse, ds["ssr"], sst, tag + " SSE");
    check(stats.df_resid, ds["df_resid"], 1.0, tag + " df_resid");
    check(stats.r2_plain, ds["rsquared"], 1.0, tag + " R2");
    check(stats.adj_r2_plain, ds["rsquared_adj"], 1.0, tag + " adj R2");
    check(-0.5 * stats.neg2_log_lik, ds["llf"], std::abs(ds["llf"].get<double>()), tag + " llf");
    // statsmodels' BIC counts p parameters; ours counts σ² too (docs/surrogate.md).
    check(stats.bic - std::log(static_cast<double>(stats.n)), ds["bic_sm"],
          std::abs(ds["bic_sm"].get<double>()), tag + " BIC");

    for (const auto& [type, key] : {std::pair{AnovaType::sequential, "anova_type1"},
                                    std::pair{AnovaType::partial, "anova_type3"}}) {
      std::map<std::string, AnovaRow> ours;
      for (const auto& r : fit.anova(type)) ours[r.source] = r;
      int compared = 0;
      for (const auto& ref : ds.at(key)) {
        const std::string src = ref.at("source").get<std::string>();
        if (src == "Intercept") continue;  // Design-Expert tables (ours) have no intercept row
        ASSERT_TRUE(ours.count(src)) << tag << " " << key << " row " << src;
        const auto& r = ours[src];
        const std::string w = tag + " " + key + " " + src;
        check(r.ss, ref["ss"], sst, w + " SS");
        check(r.df, ref["df"], 1.0, w + " df");
        if (src != "Residual") {
          check(r.f, ref["f"], 1.0, w + " F");
          check(r.p, ref["p"], 1.0, w + " p");
        }
        ++compared;
      }
      EXPECT_EQ(compared, static_cast<int>(coefs.size())) << tag << " " << key;
    }

    const auto diag = fit.diagnostics();
    for (std::size_t i = 0; i < diag.size(); ++i) {
      const std::string w = tag + " run " + diag[i].run;
      check(diag[i].leverage, ds["hat"][i], 1.0, w + " leverage");
      check(diag[i].student_internal, ds["student_internal"][i], 1.0, w + " r_int");
      check(diag[i].student_external, ds["student_external"][i], 1.0, w + " r_ext");
      check(diag[i].cooks_d, ds["cooks_d"][i], 1.0, w + " Cook's D");
      check(diag[i].dffits, ds["dffits"][i], 1.0, w + " DFFITS");
    }
    check(stats.press, ds["press"], sst, tag + " PRESS");

    const Model m = fit.model();
    const auto pts = ds.at("predict_at").get<std::vector<std::vector<double>>>();
    for (std::size_t q = 0; q < pts.size(); ++q) {
      const auto p = m.predict(pts[q], 0.95);
      const std::string w = tag + " prediction " + std::to_string(q);
      check(p.mean, ds["mean"][q], ys, w + " mean");
      check(p.se_fit, ds["mean_se"][q], ys, w + " se_fit");
      check(p.ci_low, ds["mean_ci_low"][q], ys, w + " CI low");
      check(p.ci_high, ds["mean_ci_high"][q], ys, w + " CI high");
      check(p.pi_low, ds["obs_ci_low"][q], ys, w + " PI low");
      check(p.pi_high, ds["obs_ci_high"][q], ys, w + " PI high");
    }
  }
  EXPECT_GT(check.checks, 5000);
  EXPECT_EQ(check.failures, 0);
}

}  // namespace
}  // namespace icedrill::surrogate
