// `icedrill predict` with the phase-change margin: intervals identical to the surrogate
// library's, margin / exceedance / loss-derived threshold / sublimation against hand
// computations (scipy and an independent Python Hertz–Knudsen), several models, batch CSV,
// Monte Carlo and Sobol, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "icedrill/core/csv.h"
#include "icedrill/surrogate/model.h"
#include "support/cli.h"

namespace {

using icedrill::testing::run_cli;
using Json = nlohmann::json;

template <class... A>
std::string cat(const A&... parts) {  // appending: avoids GCC 12's false -Wrestrict
  std::string s;
  (s += ... += parts);
  return s;
}

// The linear model of select_cli_test: coding of the paper, covariance 0.5·I, σ² = 4, 10 df.
std::string model_json(const std::string& response, const std::vector<double>& coef) {
  Json m = {{"schema_version", 1},
            {"kind", "icedrill.response_surface"},
            {"response", response},
            {"factors",
             {{{"name", "Kp"}, {"center", 50.5}, {"half_range", 24.75}},
              {{"name", "Cp"}, {"center", 600}, {"half_range", 200}},
              {{"name", "Kg"}, {"center", 27.5}, {"half_range", 11.25}},
              {{"name", "Cg"}, {"center", 600}, {"half_range", 100}}}},
            {"terms", {"Intercept", "Kp", "Cp", "Kg", "Cg"}},
            {"coefficients_coded", coef},
            {"sigma2", 4.0},
            {"df_resid", 10.0},
            {"design_region",
             {{"coded_min", {-2, -2, -2, -2}}, {"coded_max", {2, 2, 2, 2}}, {"coded_radius", 2}}}};
  Json cov = Json::array();
  for (int i = 0; i < 5; ++i) {
    std::vector<double> row(5, 0.0);
    row[static_cast<std::size_t>(i)] = 0.5;
    cov.push_back(row);
  }
  m["covariance_coded"] = cov;
  return m.dump();
}

// At Kp=50.5, Cp=600, Kg=16.25, Cg=500 (coded 0, 0, −1, −1) the sample model gives
// mean −159, se_fit² = 0.5·3 = 1.5, s_pred = sqrt(5.5), 10 df. scipy.stats.t:
constexpr double kMean = -159.0;
constexpr double kPiHigh2 = -153.7745512068344;         // two-sided 95 % PI upper end
constexpr double kPiHigh1 = -154.74940189275063;        // one-sided 95 % upper bound
constexpr double kExceed156 = 0.11485490176710297;      // t.sf((−156 + 159)/sqrt(5.5), 10)
constexpr double kExceedLoss = 1.1179547845347237e-09;  // same at the 1 %/1 h threshold
constexpr double kLossThreshold = -112.29221931640225;  // °C, tests/engine/ice_loss_test.cpp
// Independent Python Hertz–Knudsen (Murphy & Koop p_sat): J at −159 °C and the ice lost by the
// default grain (r 1 mm, 3000 kg/m³, 5 wt %) in 1 h; and by a 0.5 mm grain in 80 s.
constexpr double kFluxMean = 3.283117926750881e-14;
constexpr double kLossMean1h = 2.3638449072606344e-09;
constexpr double kLossMean80sSmall = 1.050597736560282e-10;
const char* kPoint = "Kp=50.5,Cp=600,Kg=16.25,Cg=500";

class PredictMarginCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = icedrill::testing::temp_dir("predict-margin");
    std::ofstream(dir_ / "sample.json") << model_json("sample_c@80s", {-150, -8, -5, 6, 3});
    std::ofstream(dir_ / "bit.json") << model_json("bit_c@80s", {-100, -10, 0, 20, -2});
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string p(const std::string& f) const { return cat("'", (dir_ / f).string(), "'"); }
  Json predict_json(const std::string& args) {
    const auto r = run_cli(cat("predict ", args, " --json"));
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    return r.exit_code == 0 ? Json::parse(r.out) : Json();
  }
  std::filesystem::path dir_;
};

// The margin's upper bound is the surrogate's own PI upper end, and predict's mean, se_fit,
// CI and PI are the surrogate library's Model::predict to the last bit (JSON keeps 17 digits).
// Checked on the model fitted to the paper's Table 4 (runs 10/14 exchanged, backward
// reduction) by `icedrill fit`, at the centre, a cube corner and an out-of-region point.
TEST_F(PredictMarginCli, IntervalsEqualTheSurrogates) {
  const std::string model = (dir_ / "fitted.json").string();
  const auto fit =
      run_cli(cat("fit --data '",
                  icedrill::testing::source_path("examples/paper/table4-runs-10-14-exchanged.csv"),
                  "' --response sample --factors-columns Kp,Cp,Kg,Cg "
                  "--ignore run,bit --reduce backward -o '",
                  model, "'"));
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const auto m = icedrill::surrogate::Model::load(model);
  for (const char* sides : {"two-sided", "upper"}) {
    for (const char* at : {"Kp=50.5,Cp=600,Kg=27.5,Cg=600", "Kp=25.75,Cp=400,Kg=16.25,Cg=700",
                           "Kp=120,Cp=600,Kg=27.5,Cg=600"}) {
      const Json j = predict_json(cat("--model '", model, "' --at ", at, " --sides ", sides,
                                      " --level 0.9 --threshold-c -150"));
      const auto& q = j["predictions"][0];
      const auto ref = m.predict(m.parse_point(at, "test"), 0.9,
                                 icedrill::surrogate::parse_sides(sides, "test"));
      EXPECT_DOUBLE_EQ(q["mean"].get<double>(), ref.mean) << at;
      EXPECT_DOUBLE_EQ(q["se_fit"].get<double>(), ref.se_fit) << at;
      EXPECT_DOUBLE_EQ(q["pi"][1].get<double>(), ref.pi_high) << at;
      EXPECT_DOUBLE_EQ(q["ci"][1].get<double>(), ref.ci_high) << at;
      if (std::string(sides) == "two-sided") {
        EXPECT_DOUBLE_EQ(q["pi"][0].get<double>(), ref.pi_low) << at;
        EXPECT_DOUBLE_EQ(q["ci"][0].get<double>(), ref.ci_low) << at;
      }
      EXPECT_EQ(q["outside_region"].get<bool>(), ref.outside_region) << at;
      EXPECT_DOUBLE_EQ(q["margin"]["upper_bound"].get<double>(), ref.pi_high);
      EXPECT_DOUBLE_EQ(q["margin"]["margin"].get<double>(), -150 - ref.pi_high);
    }
  }
  // Kp = 120 is beyond the design's 1–100: flagged.
  const Json far = predict_json(cat("--model '", model, "' --at Kp=120,Cp=600,Kg=27.5,Cg=600"));
  EXPECT_TRUE(far["predictions"][0]["outside_region"].get<bool>());
  EXPECT_NE(far["predictions"][0]["outside_reason"].get<std::string>().find("Kp"),
            std::string::npos);
}

TEST_F(PredictMarginCli, MarginAndExceedanceAgainstHandComputation) {
  const Json j =
      predict_json(cat("--model ", p("sample.json"), " --at ", kPoint, " --threshold-c -156"));
  const auto& q = j["predictions"][0];
  EXPECT_NEAR(q["mean"].get<double>(), kMean, 1e-12);
  EXPECT_NEAR(q["pi"][1].get<double>(), kPiHigh2, 1e-9);
  // margin = threshold − upper bound = −156 − (−153.7746) = −2.2254: negative, not safe.
  EXPECT_NEAR(q["margin"]["margin"].get<double>(), -156 - kPiHigh2, 1e-9);
  EXPECT_FALSE(q["margin"]["safe"].get<bool>());
  EXPECT_NEAR(q["exceedance_probability"].get<double>(), kExceed156, 1e-11);
  EXPECT_NEAR(q["margin"]["survival_probability"].get<double>(), 1 - kExceed156, 1e-11);
  EXPECT_EQ(j["threshold"]["origin"], "given (--threshold-c)");
  // One-sided bound: −156 − (−154.7494) = −1.2506.
  const Json u = predict_json(
      cat("--model ", p("sample.json"), " --at ", kPoint, " --threshold-c -156 --sides upper"));
  EXPECT_NEAR(u["predictions"][0]["margin"]["margin"].get<double>(), -156 - kPiHigh1, 1e-9);
  EXPECT_EQ(u["predictions"][0]["margin"]["bound"], "one-sided");
  // A lower one-sided interval has no upper bound: no margin, but the exceedance remains.
  const Json l = predict_json(
      cat("--model ", p("sample.json"), " --at ", kPoint, " --threshold-c -156 --sides lower"));
  EXPECT_TRUE(l["predictions"][0]["margin"].is_null());
  EXPECT_NEAR(l["predictions"][0]["exceedance_probability"].get<double>(), kExceed156, 1e-11);
  // Default threshold −70 °C.
  const Json d = predict_json(cat("--model ", p("sample.json"), " --at ", kPoint));
  EXPECT_DOUBLE_EQ(d["threshold"]["celsius"].get<double>(), -70.0);
  EXPECT_NEAR(d["predictions"][0]["margin"]["margin"].get<double>(), -70 - kPiHigh2, 1e-9);
}

TEST_F(PredictMarginCli, LossDerivedThresholdAndSublimation) {
  const Json j = predict_json(
      cat("--model ", p("sample.json"), " --at ", kPoint, " --ice-loss 1% --exposure 1h"));
  EXPECT_NEAR(j["threshold"]["celsius"].get<double>(), kLossThreshold, 1e-9);
  EXPECT_DOUBLE_EQ(j["threshold"]["acceptable_loss_fraction"].get<double>(), 0.01);
  const auto& q = j["predictions"][0];
  EXPECT_NEAR(q["margin"]["margin"].get<double>(), kLossThreshold - kPiHigh2, 1e-9);
  EXPECT_NEAR(q["exceedance_probability"].get<double>() / kExceedLoss, 1.0, 1e-6);
  // Closed forms evaluated the same way: round-off only.
  EXPECT_NEAR(q["sublimation"]["flux_at_mean_kg_m2_s"].get<double>() / kFluxMean, 1.0, 1e-10);
  EXPECT_NEAR(q["sublimation"]["loss_at_mean"].get<double>() / kLossMean1h, 1.0, 1e-10);
  // A 0.5 mm grain over 80 s; "0.01" as a fraction is the same as "1%".
  const Json s = predict_json(cat("--model ", p("sample.json"), " --at ", kPoint,
                                  " --ice-loss 0.01 --exposure 80s --grain-radius-mm 0.5"));
  EXPECT_NEAR(s["predictions"][0]["sublimation"]["loss_at_mean"].get<double>() / kLossMean80sSmall,
              1.0, 1e-10);
  EXPECT_DOUBLE_EQ(s["threshold"]["exposure_s"].get<double>(), 80.0);
}

TEST_F(PredictMarginCli, SeveralModelsAndHumanOutput) {
  const Json j =
      predict_json(cat("--model ", p("bit.json"), " --model ", p("sample.json"), " --at ", kPoint));
  ASSERT_EQ(j["models"].size(), 2u);
  EXPECT_EQ(j["models"][0]["response"], "bit_c@80s");
  // bit: −100 + 20·(−1) − 2·(−1) = −118.
  EXPECT_NEAR(j["models"][0]["predictions"][0]["mean"].get<double>(), -118.0, 1e-12);
  EXPECT_NEAR(j["models"][1]["predictions"][0]["mean"].get<double>(), kMean, 1e-12);
  const auto r = run_cli(
      cat("predict --model ", p("bit.json"), " --model ", p("sample.json"), " --at ", kPoint));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("margin"), std::string::npos);
  EXPECT_NE(r.out.find("conditional on the surrogate's error model"), std::string::npos);
  EXPECT_NE(r.out.find("bit_c@80s"), std::string::npos);
}

TEST_F(PredictMarginCli, BatchCsvWithMarginsAndOutOfRegionFlags) {
  std::ofstream(dir_ / "points.csv")
      << "id,Kp,Cp,Kg,Cg\na,50.5,600,16.25,500\nb,50.5,600,100,600\n";
  const std::string out = (dir_ / "predicted.csv").string();
  const auto r = run_cli(cat("predict --model ", p("bit.json"), " --model ", p("sample.json"),
                             " --data ", p("points.csv"), " --threshold-c -156 -o '", out, "'"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = icedrill::core::read_csv(out);
  ASSERT_EQ(t.rows.size(), 2u);
  const auto margin = t.column("sample_c@80s:margin");
  EXPECT_NEAR(t.number(0, margin), -156 - kPiHigh2, 1e-7);  // written with 10 digits
  EXPECT_NEAR(t.number(0, t.column("sample_c@80s:p_exceed")), kExceed156, 1e-10);
  EXPECT_EQ(t.rows[0][t.column("sample_c@80s:outside_region")], "0");
  EXPECT_EQ(t.rows[1][t.column("sample_c@80s:outside_region")], "1");  // Kg = 100 > 50
  EXPECT_EQ(t.rows[1][t.column("bit_c@80s:outside_region")], "1");
  EXPECT_EQ(t.rows[0][t.column("id")], "a");
  // Without a threshold option the CSV keeps docs/surrogate.md's columns; --margin adds them with
  // the default −70 °C.
  const auto plain =
      run_cli(cat("predict --model ", p("sample.json"), " --data ", p("points.csv")));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.out.find("margin"), std::string::npos);
  const auto with =
      run_cli(cat("predict --model ", p("sample.json"), " --data ", p("points.csv"), " --margin"));
  ASSERT_EQ(with.exit_code, 0) << with.err;
  const auto tw = icedrill::core::parse_csv(with.out, "stdout");
  EXPECT_NEAR(tw.number(0, tw.column("margin")), -70 - kPiHigh2, 1e-7);
}

// T = −150 + 6 Kg_c + 3 Cg_c with Kg_c, Cg_c ~ U(−1, 1): mean −150, variance 36/3 + 9/3 = 15,
// Sobol S = ST = (0.8, 0.2); P(T < −150) = 0.5 by symmetry, with or without model error
// (the mean and the se_fit are symmetric in the draws).
TEST_F(PredictMarginCli, MonteCarloAndSobolThroughTheModel) {
  const Json j = predict_json(cat("--model ", p("sample.json"), " --at ", kPoint,
                                  " --threshold-c -150 --dist 'Kg=uniform(16.25,38.75)'"
                                  " --dist 'Cg=uniform(500,700)' --mc-samples 20000"));
  const auto& u = j["uncertainty"];
  const auto& m = u["models"][0];
  const auto& t = m["temperature"];
  // Mean within 5 Monte Carlo SEs; sd within 2 % (relative SE of an sd at n = 20000: 0.5 %).
  EXPECT_NEAR(t["mean"].get<double>(), -150.0, 5 * t["mean_se"].get<double>());
  EXPECT_NEAR(t["sd"].get<double>() / std::sqrt(15.0), 1.0, 0.02);
  EXPECT_NEAR(m["p_survive_mean_response"].get<double>(), 0.5,
              5 * m["p_survive_mean_response_se"].get<double>());
  EXPECT_NEAR(m["p_survive_with_model_error"].get<double>(), 0.5,
              5 * m["p_survive_with_model_error_se"].get<double>());
  EXPECT_DOUBLE_EQ(m["fraction_outside_region"].get<double>(), 0.0);
  const auto& idx = u["sobol"][0]["indices"];
  ASSERT_EQ(idx.size(), 2u);
  const double want[2] = {0.8, 0.2};
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(idx[i]["first_order"].get<double>(), want[i],
                4 * idx[i]["first_order_se"].get<double>());
    EXPECT_NEAR(idx[i]["total"].get<double>(), want[i], 4 * idx[i]["total_se"].get<double>());
    EXPECT_LT(idx[i]["first_order_se"].get<double>(), 0.05);
  }
  // Same seed, same answer.
  const Json again = predict_json(cat("--model ", p("sample.json"), " --at ", kPoint,
                                      " --threshold-c -150 --dist 'Kg=uniform(16.25,38.75)'"
                                      " --dist 'Cg=uniform(500,700)' --mc-samples 20000"));
  EXPECT_EQ(again["uncertainty"], u);
}

TEST_F(PredictMarginCli, BadInputExitsTwoWithOneLine) {
  std::ofstream(dir_ / "points.csv") << "Kp,Cp,Kg,Cg\n50.5,600,16.25,500\n";
  const std::string out = (dir_ / "predicted.csv").string();
  const std::string model = cat("predict --model ", p("sample.json"));
  const std::vector<std::string> bad = {
      cat(model, " --at ", kPoint, " --dist 'Kx=uniform(1,2)'"),
      cat(model, " --at ", kPoint, " --dist 'Kg=uniform(2,1)'"),
      cat(model, " --at ", kPoint, " --dist 'Kg=lognormal(1,2)'"),
      cat(model, " --at ", kPoint, " --dist 'Kg=uniform(5,50)' --dist 'Kg=normal(20,1)'"),
      cat(model, " --data ", p("points.csv"), " --dist 'Kg=uniform(5,50)'"),
      cat(model, " --at ", kPoint, " --ice-loss 1%"),
      cat(model, " --at ", kPoint, " --ice-loss 0 --exposure 1h"),
      cat(model, " --at ", kPoint, " --ice-loss 1% --exposure -3h"),
      cat(model, " --at ", kPoint, " --ice-loss 1% --exposure 1h --threshold-c -80"),
      cat(model, " --at ", kPoint, " --grain-radius-mm 0"),
      cat(model, " --at ", kPoint, " --mc-samples 1 --dist 'Kg=uniform(5,50)'"),
      cat(model, " --at ", kPoint, " --dist 'Kg=uniform(5,50)' --sobol-samples 3"),
      cat(model, " --model ", p("nope.json"), " --at ", kPoint),
  };
  for (const auto& args : bad) {
    const auto r = run_cli(cat(args, " -o '", out, "'"));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(icedrill::testing::line_count(r.err), 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

}  // namespace
