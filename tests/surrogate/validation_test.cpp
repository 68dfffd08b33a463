// VALIDATION.md's response-surface numbers: Montgomery Example 11.2 and Problem 11.1
// (Design-Expert output) and the 4-factor CCD's leverages and relative standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/response_surface.h"
#include "test_data.h"

namespace icedrill::surrogate {
namespace {

// The published figures are printed to 4–5 significant digits, so a relative tolerance of
// 1e-4 plus half a unit of the last printed digit is what "equal to the digits given" means.
void expect_printed(double actual, double published, double last_digit, const char* what) {
  const double tol = std::max(1e-4 * std::abs(published), 0.5 * last_digit);
  EXPECT_NEAR(actual, published, tol) << what;
}

std::map<std::string, AnovaRow> rows_by_name(const std::vector<AnovaRow>& rows) {
  std::map<std::string, AnovaRow> m;
  for (const auto& r : rows) m[r.source] = r;
  return m;
}

TEST(Montgomery11_2, CoefficientsOfTheFullQuadratic) {
  RsmData d = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  const auto c = fit.coefficients();
  ASSERT_EQ(c.size(), 6u);
  const std::map<std::string, double> want{{"Intercept", 79.94}, {"x1", 0.995},
                                           {"x2", 0.5152},       {"x1:x2", 0.25},
                                           {"x1^2", -1.37625},   {"x2^2", -1.00125}};
  for (const auto& row : c) {
    ASSERT_TRUE(want.count(row.term)) << row.term;
    EXPECT_NEAR(row.estimate, want.at(row.term), 1e-4 * std::abs(want.at(row.term))) << row.term;
  }
}

TEST(Montgomery11_2, AnovaTypeIII) {
  RsmData d = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  auto a = rows_by_name(fit.anova(AnovaType::partial));
  expect_printed(a["x1"].f, 111.93, 0.01, "F x1");
  expect_printed(a["x2"].f, 30.01, 0.01, "F x2");
  expect_printed(a["x2"].p, 0.00093, 0.00001, "p x2");
  expect_printed(a["x1:x2"].f, 3.53, 0.01, "F x1x2");
  expect_printed(a["x1:x2"].p, 0.1022, 0.0001, "p x1x2");
  expect_printed(a["x1^2"].f, 186.22, 0.01, "F x1^2");
  expect_printed(a["x2^2"].f, 98.56, 0.01, "F x2^2");
  expect_printed(a["Model"].ss, 28.2478, 0.0001, "model SS");
  expect_printed(a["Model"].f, 79.85, 0.01, "model F");
  EXPECT_EQ(a["Model"].df, 5);
  expect_printed(a["Residual"].ss, 0.4953, 0.0001, "residual SS");
  EXPECT_EQ(a["Residual"].df, 7);
  expect_printed(a["Lack of Fit"].ss, 0.2833, 0.0001, "LOF SS");
  EXPECT_EQ(a["Lack of Fit"].df, 3);
  expect_printed(a["Lack of Fit"].f, 1.782, 0.001, "LOF F");
  expect_printed(a["Lack of Fit"].p, 0.2897, 0.0001, "LOF p");
  expect_printed(a["Pure Error"].ss, 0.2120, 0.0001, "PE SS");
  EXPECT_EQ(a["Pure Error"].df, 4);
  expect_printed(a["Cor Total"].ss, 28.7431, 0.0001, "cor total");
}

TEST(Montgomery11_2, FitStatistics) {
  RsmData d = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  const auto s = fit.statistics();
  expect_printed(s.r2, 0.9828, 0.0001, "R2");
  expect_printed(s.adj_r2, 0.9705, 0.0001, "adj R2");
  expect_printed(s.press, 2.3458, 0.0001, "PRESS");
  expect_printed(s.pred_r2, 0.9184, 0.0001, "pred R2");
  expect_printed(s.adeq_precision, 23.018, 0.001, "adequate precision");
}

TEST(Montgomery11_2, IntervalsAtTheCentre) {
  RsmData d = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  const Model m = fit.model();
  const auto p = m.predict({0.0, 0.0}, 0.95);
  expect_printed(p.ci_low, 79.659, 0.001, "CI low");
  expect_printed(p.ci_high, 80.221, 0.001, "CI high");
  expect_printed(p.pi_low, 79.251, 0.001, "PI low");
  expect_printed(p.pi_high, 80.629, 0.001, "PI high");
  EXPECT_FALSE(p.outside_region);
}

TEST(Montgomery11_2, CooksDistance) {
  RsmData d = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  const std::vector<double> want{0.4089, 0.2931, 0.4516, 0.3293, 0.0012, 0.0954, 0.0026,
                                 0.0424, 0.0144, 0.3965, 0.3407, 0.2887, 0.4571};
  const auto diag = fit.diagnostics();
  ASSERT_EQ(diag.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    expect_printed(diag[i].cooks_d, want[i], 0.0001, ("Cook's D run " + diag[i].run).c_str());
}

TEST(Montgomery11_1, CurvatureModelDesignExpertStatistics) {
  RsmData d = testdata::montgomery_11_1();
  ResponseSurfaceFit fit(d, parse_model("linear+curvature", d.factor_names(), "test"));
  ASSERT_TRUE(fit.has_curvature());
  const auto c = fit.coefficients();
  std::map<std::string, double> est;
  for (const auto& r : c) est[r.term] = r.estimate;
  expect_printed(est["Intercept"], 84.00, 0.01, "intercept");
  expect_printed(est["A"], 0.25, 0.01, "A");
  expect_printed(est["B"], 0.85, 0.01, "B");
  expect_printed(est["Curvature"], 0.20, 0.01, "curvature");
  const auto s = fit.statistics();
  expect_printed(s.std_dev, 0.2449, 0.0001, "std dev");
  expect_printed(s.cv_percent, 0.291, 0.001, "C.V. %");
  expect_printed(s.r2, 0.9290, 0.0001, "R2 (Design-Expert)");
  expect_printed(s.adj_r2, 0.8935, 0.0001, "adj R2 (Design-Expert)");
  expect_printed(s.r2_plain, 0.9306, 0.0001, "R2 plain");
  expect_printed(s.adj_r2_plain, 0.8786, 0.0001, "adj R2 plain");
  expect_printed(s.press, 0.9956, 0.0001, "PRESS");
  expect_printed(s.pred_r2, 0.7123, 0.0001, "pred R2");
  expect_printed(s.adeq_precision, 12.702, 0.001, "adequate precision");
  // Curvature is its own ANOVA row and not part of the model row.
  auto a = rows_by_name(fit.anova());
  EXPECT_EQ(a["Model"].df, 2);
  EXPECT_EQ(a["Curvature"].df, 1);
  EXPECT_NEAR(a["Model"].ss + a["Curvature"].ss + a["Residual"].ss, a["Cor Total"].ss, 1e-12);
}

// Leverages and relative standard errors of the rotatable 4-factor CCD with 6 centres
// (printed to 4 digits in VALIDATION.md).
TEST(Ccd4, LeveragesAndRelativeStandardErrors) {
  const auto x = testdata::ccd4(6);
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(1.0 + static_cast<double>(i));
  RsmData d = testdata::coded_data(x, y, {"A", "B", "C", "D"});
  ResponseSurfaceFit fit(d, parse_model("quadratic", d.factor_names(), "test"));
  ASSERT_EQ(fit.terms().size(), 15u);
  const auto& h = fit.least_squares().leverage;
  for (int i = 0; i < 24; ++i) expect_printed(h(i), 0.5833, 0.0001, "cube/axial leverage");
  for (int i = 24; i < 30; ++i) expect_printed(h(i), 0.1667, 0.0001, "centre leverage");
  // sqrt(x'(X'X)^-1 x) from the unscaled covariance (σ² = 1).
  Model m = fit.model();
  m.covariance = fit.least_squares().xtx_inv;
  m.sigma2 = 1.0;
  for (const auto& pt : std::vector<std::vector<double>>{
           {1, 1, 1, 1}, {-1, 1, -1, 1}, {2, 0, 0, 0}, {0, 0, -2, 0}}) {
    expect_printed(m.predict(pt).se_fit, 0.7638, 0.0001, "relative SE");
  }
  expect_printed(m.predict({0, 0, 0, 0}).se_fit, 0.4082, 0.0001, "relative SE at centre");
  // Residual df 15 = pure error 5 + lack of fit 10 (VALIDATION.md, DOE section).
  const auto lof = fit.lack_of_fit();
  EXPECT_EQ(lof.df_pe, 5);
  EXPECT_EQ(lof.df_lof, 10);
}

}  // namespace
}  // namespace icedrill::surrogate
