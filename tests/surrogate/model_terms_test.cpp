// Terms and formulas, the actual-unit equation, the model file round trip, the fit summary
// and the reduction methods other than backward-by-p.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"
#include "icedrill/surrogate/fit_summary.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/reduction.h"
#include "test_data.h"

namespace icedrill::surrogate {
namespace {

const std::vector<std::string> kNames{"Kp", "Cp", "Kg", "Cg"};

TEST(Terms, OrdersAndNames) {
  EXPECT_EQ(terms_of_order("quadratic", 4).size(), 15u);
  EXPECT_EQ(terms_of_order("2fi", 4).size(), 11u);
  EXPECT_EQ(terms_of_order("cubic", 3).size(), 20u);
  EXPECT_EQ(term_names(terms_of_order("quadratic", 2), {"A", "B"}),
            (std::vector<std::string>{"Intercept", "A", "B", "A:B", "A^2", "B^2"}));
  EXPECT_EQ(term_names(parse_model("Kp + Cp + Kp:Cp + Kp^2 + Cg^2:Kp", kNames, "t"), kNames),
            (std::vector<std::string>{"Intercept", "Kp", "Cp", "Kp:Cp", "Kp^2", "Kp:Cg^2"}));
  EXPECT_EQ(term_names(parse_model("linear + Kp:Cp + Kp:Cp", kNames, "t"), kNames).size(), 6u);
  const auto c = parse_model("Curvature + 2fi", {"A", "B"}, "t");
  EXPECT_TRUE(c.back().curvature);  // curvature is always last
  EXPECT_THROW(parse_model("Kp + Zz", kNames, "t"), core::InputError);
  EXPECT_THROW(parse_model("Kp^x", kNames, "t"), core::InputError);
  EXPECT_THROW(parse_model("quartic", kNames, "t"), core::InputError);
  auto h = term_names(hierarchical_closure(parse_model("Kp:Cp + Kg^2", kNames, "t")), kNames);
  std::sort(h.begin(), h.end());
  EXPECT_EQ(h, (std::vector<std::string>{"Cp", "Intercept", "Kg", "Kg^2", "Kp", "Kp:Cp"}));
}

// Generated data over the paper's coding with an actual-unit coding that is not ±1.
RsmData paper_like(std::uint64_t seed, const std::string& truth, double sigma) {
  core::Rng rng(seed);
  const auto x = testdata::ccd4(6);
  const auto terms = parse_model(truth, kNames, "truth");
  RsmData d;
  d.factors = {
      {"Kp", "", 50.5, 24.75}, {"Cp", "", 600, 200}, {"Kg", "", 27.5, 11.25}, {"Cg", "", 600, 100}};
  d.actual.resize(30, 4);
  d.y.resize(30);
  for (int i = 0; i < 30; ++i) {
    double m = -150;
    for (std::size_t t = 1; t < terms.size(); ++t) m += 4.0 * terms[t].eval(x[i].data());
    for (int j = 0; j < 4; ++j) d.actual(i, j) = d.factors[j].to_actual(x[i][j]);
    d.y(i) = m + rng.normal(0.0, sigma);
    d.runs.push_back(std::to_string(i + 1));
  }
  return d;
}

TEST(ActualUnits, EquationEqualsTheCodedModelEverywhere) {
  const RsmData d = paper_like(1, "quadratic", 1.0);
  ResponseSurfaceFit fit(d, terms_of_order("quadratic", 4));
  const auto eq = to_actual_units(fit.terms(), fit.least_squares().beta, d.factors);
  const Model m = fit.model();
  core::Rng rng(2);
  for (int q = 0; q < 100; ++q) {
    const double x[4] = {rng.uniform(1, 100), rng.uniform(200, 1000), rng.uniform(5, 50),
                         rng.uniform(400, 800)};
    double y = 0;
    for (const auto& [t, c] : eq) {
      double v = 1;
      for (int j = 0; j < 4; ++j) v *= std::pow(x[j], t.powers[j]);
      y += c * v;
    }
    // Expanding (x − c)^2/h^2 cancels large terms (Cp² ~ 1e6): agreement to 1e-9 of the
    // response's size, not to machine epsilon.
    EXPECT_NEAR(y, m.mean(x), 1e-9 * 200) << q;
  }
}

TEST(ModelFile, RoundTripPredictsTheSame) {
  const RsmData d = paper_like(3, "quadratic", 1.0);
  const Model m = ResponseSurfaceFit(d, terms_of_order("quadratic", 4)).model();
  const Model r = Model::from_json(core::parse_json(m.to_json().dump()), "mem");
  const std::vector<double> x{40, 700, 20, 500};
  const auto a = m.predict(x, 0.9, IntervalSides::lower),
             b = r.predict(x, 0.9, IntervalSides::lower);
  EXPECT_DOUBLE_EQ(a.mean, b.mean);
  EXPECT_DOUBLE_EQ(a.se_fit, b.se_fit);
  EXPECT_DOUBLE_EQ(a.ci_low, b.ci_low);
  EXPECT_TRUE(std::isinf(a.ci_high));
  Eigen::MatrixXd pts(1, 4);
  pts << 40, 700, 20, 500;
  Eigen::VectorXd mean, se;
  r.predict_batch(pts, mean, &se);
  EXPECT_NEAR(mean(0), a.mean, 1e-12 * std::abs(a.mean));
  EXPECT_NEAR(se(0), a.se_fit, 1e-12 * a.se_fit);
  core::Json bad = m.to_json();
  bad["schema_version"] = 2;
  EXPECT_THROW(Model::from_json(bad, "mem"), core::InputError);
}

TEST(FitSummary, SuggestsQuadraticForMontgomery11_2) {
  const auto s = summarize_orders(testdata::montgomery_11_2());
  EXPECT_EQ(s.suggested, "quadratic");
  ASSERT_GE(s.orders.size(), 4u);
  EXPECT_FALSE(s.orders.back().estimable);  // cubic is aliased on a CCD
}

bool contains_term(const std::vector<Term>& v, const Term& t) {
  return std::find(v.begin(), v.end(), t) != v.end();
}

// The stopping rule of each method holds at its result, the strong true terms are all kept,
// and hierarchy is respected when asked for. (Which null terms enter by chance depends on
// the noise, so the exact set is not asserted beyond the truth.)
TEST(Reduction, StoppingRulesHoldAndStrongTermsAreKept) {
  const RsmData d = paper_like(5, "Kp + Cp + Kg:Cg + Kp^2", 0.5);
  const auto full = terms_of_order("quadratic", 4);
  const auto truth = parse_model("Kp + Cp + Kg:Cg + Kp^2", kNames, "truth");
  for (auto method :
       {ReductionMethod::backward, ReductionMethod::forward, ReductionMethod::stepwise}) {
    for (auto crit :
         {ReductionCriterion::p_value, ReductionCriterion::aicc, ReductionCriterion::bic}) {
      for (bool hier : {false, true}) {
        ReductionOptions o;
        o.method = method;
        o.criterion = crit;
        o.hierarchy = hier;
        const auto r = reduce_model(d, full, o);
        const std::string tag = std::to_string(static_cast<int>(method)) + "/" +
                                std::to_string(static_cast<int>(crit)) + (hier ? "/h" : "");
        // Forward steps under hierarchy reach Kg:Cg only through Kg and Cg, which have no
        // effect of their own here: there the interaction may rightly stay out.
        for (const auto& t : truth) {
          if (hier && method != ReductionMethod::backward && t.order() == 2 && t.powers[2] == 1)
            continue;
          EXPECT_TRUE(contains_term(r.terms, t)) << tag << " " << t.name(kNames);
        }
        if (hier) {
          EXPECT_TRUE(is_hierarchical(r.terms)) << tag;
        }
        ResponseSurfaceFit fit(d, r.terms);
        const auto p = fit.term_p_values();
        auto crit_of = [&](const std::vector<Term>& ts) {
          const auto s = ResponseSurfaceFit(d, ts).statistics();
          return crit == ReductionCriterion::aicc ? s.aicc : s.bic;
        };
        const double here = crit == ReductionCriterion::p_value ? 0.0 : crit_of(r.terms);
        // No kept term could leave (backward rule) ...
        if (method != ReductionMethod::forward) {
          for (std::size_t j = 1; j < r.terms.size(); ++j) {
            bool parent = false;
            for (const auto& u : r.terms)
              parent = parent || (!(u == r.terms[j]) && u.contains(r.terms[j]));
            if (hier && parent) continue;
            if (crit == ReductionCriterion::p_value) {
              EXPECT_LE(p[j], o.alpha_out) << tag << " " << r.terms[j].name(kNames);
            } else {
              auto less = r.terms;
              less.erase(less.begin() + static_cast<long>(j));
              EXPECT_GE(crit_of(less), here) << tag << " " << r.terms[j].name(kNames);
            }
          }
        }
        // ... and no excluded term could enter (forward rule).
        if (method != ReductionMethod::backward) {
          for (const auto& t : full) {
            if (contains_term(r.terms, t)) continue;
            if (hier) {
              bool missing_parent = false;
              for (const auto& u : full)
                missing_parent =
                    missing_parent || (!(u == t) && t.contains(u) && !contains_term(r.terms, u));
              if (missing_parent) continue;
            }
            auto more = r.terms;
            more.push_back(t);
            if (crit == ReductionCriterion::p_value) {
              ResponseSurfaceFit f2(d, more);
              EXPECT_GE(f2.term_p_values().back(), o.alpha_in) << tag << " " << t.name(kNames);
            } else {
              EXPECT_GE(crit_of(more), here) << tag << " " << t.name(kNames);
            }
          }
        }
      }
    }
  }
  // Forced terms stay.
  ReductionOptions o;
  o.method = ReductionMethod::backward;
  o.forced = {parse_term("Cg^2", kNames, "t")};
  const auto r = reduce_model(d, full, o);
  EXPECT_TRUE(contains_term(r.terms, o.forced[0]));
}

}  // namespace
}  // namespace icedrill::surrogate
