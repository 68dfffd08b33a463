// The seed paper's Table 4 (VALIDATION.md): run checks on the published data, and backward
// elimination on the data with runs 10 and 14 exchanged giving the paper's Eqs. 3–4 terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "icedrill/surrogate/dataset.h"
#include "icedrill/surrogate/reduction.h"
#include "icedrill/surrogate/run_checks.h"
#include "support/cli.h"

namespace icedrill::surrogate {
namespace {

// The paper's coding: ±2 coded spans the table's ranges (rotatable CCD, α = 2).
std::vector<FactorCoding> paper_coding() {
  return {{"Kp", "W/(m K)", 50.5, 24.75},
          {"Cp", "J/(kg K)", 600, 200},
          {"Kg", "W/(m K)", 27.5, 11.25},
          {"Cg", "J/(kg K)", 600, 100}};
}

LoadedData load(const std::string& file, const std::string& response) {
  DataSelection sel;
  sel.response = response;
  sel.factor_columns = {"Kp", "Cp", "Kg", "Cg"};
  sel.coding = paper_coding();
  return select_data(core::read_csv(testing::source_path("examples/paper/" + file)), sel);
}

std::set<std::string> flagged_runs(const std::vector<RunFlag>& flags) {
  std::set<std::string> s;
  for (const auto& f : flags) s.insert(f.run);
  return s;
}

class Table4Published : public ::testing::TestWithParam<std::string> {};

TEST_P(Table4Published, FlagsRuns10And14WithReasonsNotRun11) {
  auto ld = load("table4-as-published.csv", GetParam());
  ResponseSurfaceFit fit(ld.data, parse_model("quadratic", ld.data.factor_names(), "test"));
  const auto flags =
      check_runs(fit, RunCheckOptions{}, ld.other_responses, ld.other_response_names);
  std::string all;
  for (const auto& f : flags) all += f.run + " [" + f.kind + "] " + f.message + "\n";
  SCOPED_TRACE(all);
  const auto runs = flagged_runs(flags);
  EXPECT_TRUE(runs.count("10"));
  EXPECT_TRUE(runs.count("14"));
  EXPECT_FALSE(runs.count("11"));
  // The reasons: run 14 is an inconsistent replicate, run 10 copies another setting's values.
  bool r14 = false, r10 = false;
  for (const auto& f : flags) {
    r14 = r14 || (f.run == "14" && f.kind == "replicate_mismatch");
    r10 = r10 || (f.run == "10" && f.kind == "identical_response");
  }
  EXPECT_TRUE(r14);
  EXPECT_TRUE(r10);
}

// VALIDATION.md's externally studentised residuals of the full quadratic (2 decimals).
TEST(Table4, StudentisedResidualsOfThePublishedData) {
  struct Want {
    std::string response;
    std::string run;
    double t;
  };
  for (const auto& w : std::vector<Want>{{"sample", "10", -2.98},
                                         {"bit", "10", -3.13},
                                         {"sample", "14", 3.39},
                                         {"bit", "14", 1.80},
                                         {"bit", "11", 3.20}}) {
    auto ld = load("table4-as-published.csv", w.response);
    ResponseSurfaceFit fit(ld.data, parse_model("quadratic", ld.data.factor_names(), "test"));
    for (const auto& d : fit.diagnostics()) {
      if (d.run == w.run) {
        EXPECT_NEAR(d.student_external, w.t, 0.005) << w.response << w.run;
      }
    }
  }
}

struct Reduced {
  std::string response;
  std::vector<std::string> terms;
  double r2;
};

class Table4Exchanged : public ::testing::TestWithParam<Reduced> {};

TEST_P(Table4Exchanged, BackwardEliminationKeepsThePaperTerms) {
  const auto& want = GetParam();
  auto ld = load("table4-runs-10-14-exchanged.csv", want.response);
  const auto names = ld.data.factor_names();
  ReductionOptions o;
  o.method = ReductionMethod::backward;
  o.alpha_out = 0.10;
  for (bool hierarchy : {false, true}) {
    o.hierarchy = hierarchy;
    auto r = reduce_model(ld.data, parse_model("quadratic", names, "test"), o);
    auto kept = term_names(r.terms, names);
    std::vector<std::string> expect = {"Intercept"};
    expect.insert(expect.end(), want.terms.begin(), want.terms.end());
    EXPECT_EQ(kept, expect) << "hierarchy " << hierarchy;
    ResponseSurfaceFit fit(ld.data, r.terms);
    // VALIDATION.md prints R² to 3 digits ("≈ 0.776").
    EXPECT_NEAR(fit.statistics().r2, want.r2, 0.0005);
  }
}

INSTANTIATE_TEST_SUITE_P(Responses, Table4Published, ::testing::Values("bit", "sample"));
INSTANTIATE_TEST_SUITE_P(
    Responses, Table4Exchanged,
    ::testing::Values(Reduced{"bit", {"Kp", "Cp", "Kg", "Kp^2", "Kg^2"}, 0.776},
                      Reduced{"sample", {"Kp", "Cp", "Kg", "Cg", "Kp:Cp", "Kp^2", "Cp^2"}, 0.969}));

}  // namespace
}  // namespace icedrill::surrogate

namespace icedrill::surrogate {
namespace {

// VALIDATION.md: as published (no exchange) the same procedure gives other terms and much
// lower R² (bit ≈ 0.59, sample ≈ 0.82; two printed digits, so ±0.005).
TEST(Table4, AsPublishedBackwardGivesOtherTermsAndLowerR2) {
  for (const auto& [resp, r2, paper] :
       std::vector<std::tuple<std::string, double, std::vector<std::string>>>{
           {"bit", 0.59, {"Intercept", "Kp", "Cp", "Kg", "Kp^2", "Kg^2"}},
           {"sample", 0.82, {"Intercept", "Kp", "Cp", "Kg", "Cg", "Kp:Cp", "Kp^2", "Cp^2"}}}) {
    auto ld = load("table4-as-published.csv", resp);
    ReductionOptions o;
    o.method = ReductionMethod::backward;
    auto r = reduce_model(ld.data, parse_model("quadratic", ld.data.factor_names(), "test"), o);
    EXPECT_NE(term_names(r.terms, ld.data.factor_names()), paper) << resp;
    EXPECT_NEAR(ResponseSurfaceFit(ld.data, r.terms).statistics().r2, r2, 0.005) << resp;
  }
}

}  // namespace
}  // namespace icedrill::surrogate

namespace icedrill::surrogate {
namespace {

// The reference campaign's own CCD (examples/paper/results/results-calibrated.csv): one
// deterministic mechanical run, every design point a lane, so the six centre replicates
// agree exactly and the quadratic's lack of fit is smooth curvature (the sample goes as
// 1/C_p). The plain checks read it as bad data (bit run 11 an outlier; sample runs 14 and 23
// swapped); the smooth-misfit check turns those into lack_of_fit notes.
TEST(ReferenceCampaign, CurvatureOfTheLanesIsANoteNotABadRun) {
  struct Want {
    std::string response;
    std::set<std::string> runs;  // flagged by the plain checks, noted by the default
  };
  for (const auto& w : std::vector<Want>{{"bit_c@80s", {"11"}}, {"sample_c@80s", {"14", "23"}}}) {
    auto ld = load("results/results-calibrated.csv", w.response);
    ResponseSurfaceFit fit(ld.data, parse_model("quadratic", ld.data.factor_names(), "test"));
    RunCheckOptions plain;
    plain.smooth_misfit_check = false;
    EXPECT_EQ(flagged_runs(check_runs(fit, plain, ld.other_responses, ld.other_response_names)),
              w.runs)
        << w.response;
    std::vector<RunFlag> notes;
    const auto flags =
        check_runs(fit, RunCheckOptions{}, ld.other_responses, ld.other_response_names, &notes);
    EXPECT_TRUE(flags.empty()) << w.response << ": " << flags.front().message;
    EXPECT_EQ(flagged_runs(notes), w.runs) << w.response;
    for (const auto& n : notes) EXPECT_EQ(n.kind, "lack_of_fit");
  }
}

// The calibrated CCD (examples/paper/results-gr/; docs/validation.md, "The calibrated CCD"):
// every CCD run at G_r* = 63.1 MPa. The RMSE against Table 4 (runs 10 and 14 exchanged) is
// recomputed here apart from gr-calibrate.py, each paper run matched to the simulated row
// with its factor values, and must equal the page's two decimals; the main effects' signs
// are the page's (6 of 7 as the paper's: the soil conductivity warms the sample here); the
// run checks flag nothing.
TEST(CalibratedCampaign, RmseAgainstTable4AndMainEffectSignsAsDocumented) {
  const auto sim =
      core::read_csv(testing::source_path("examples/paper/results-gr/results-calibrated.csv"));
  const auto paper =
      core::read_csv(testing::source_path("examples/paper/table4-runs-10-14-exchanged.csv"));
  std::vector<std::pair<std::size_t, std::size_t>> factor_cols;  // (paper, sim)
  for (const char* f : {"Kp", "Cp", "Kg", "Cg"})
    factor_cols.emplace_back(paper.column(f), sim.column(f));
  auto same_setting = [&](std::size_t ps, std::size_t ss) {
    for (const auto& [pc, sc] : factor_cols) {
      const double a = paper.number(ps, pc), b = sim.number(ss, sc);
      if (std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(a))) return false;
    }
    return true;
  };
  const std::size_t sim_bit = sim.column("bit_c@80s"), sim_sample = sim.column("sample_c@80s");
  const std::size_t paper_bit = paper.column("bit"), paper_sample = paper.column("sample");
  ASSERT_EQ(paper.rows.size(), 30u);
  ASSERT_EQ(sim.rows.size(), 30u);
  double sq_bit = 0.0, sq_sample = 0.0;
  for (std::size_t p = 0; p < paper.rows.size(); ++p) {
    std::size_t s = 0;
    while (s < sim.rows.size() && !same_setting(p, s)) ++s;
    ASSERT_LT(s, sim.rows.size()) << "paper run " << paper.rows[p][0] << " has no simulated row";
    const double db = sim.number(s, sim_bit) - paper.number(p, paper_bit);
    const double ds = sim.number(s, sim_sample) - paper.number(p, paper_sample);
    sq_bit += db * db;
    sq_sample += ds * ds;
  }
  EXPECT_NEAR(std::sqrt(sq_bit / 30.0), 20.37, 0.005);
  EXPECT_NEAR(std::sqrt(sq_sample / 30.0), 25.20, 0.005);

  struct Want {
    std::string response;
    std::vector<std::pair<std::string, int>> signs;
  };
  for (const auto& w :
       std::vector<Want>{{"bit_c@80s", {{"Kp", -1}, {"Cp", -1}, {"Kg", -1}}},
                         {"sample_c@80s", {{"Kp", +1}, {"Cp", -1}, {"Kg", +1}, {"Cg", +1}}}}) {
    auto ld = load("results-gr/results-calibrated.csv", w.response);
    ResponseSurfaceFit fit(ld.data, parse_model("quadratic", ld.data.factor_names(), "test"));
    const auto coefs = fit.coefficients(0.95);
    for (const auto& [term, sign] : w.signs) {
      const auto c = std::find_if(coefs.begin(), coefs.end(),
                                  [&](const Coefficient& x) { return x.term == term; });
      ASSERT_NE(c, coefs.end()) << w.response << " " << term;
      EXPECT_EQ(c->estimate > 0 ? 1 : -1, sign) << w.response << " " << term << " " << c->estimate;
    }
    EXPECT_TRUE(
        check_runs(fit, RunCheckOptions{}, ld.other_responses, ld.other_response_names).empty())
        << w.response;
  }
}

}  // namespace
}  // namespace icedrill::surrogate
