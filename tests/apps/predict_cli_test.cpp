// `icedrill predict` through the real binary: prediction from the model file alone, batch
// prediction from CSV, one-sided intervals, the outside-region flag and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace icedrill::testing {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

class PredictCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("predict-cli");
    // Fit from a copy of the data, then delete the copy: prediction must need only the model.
    fs::copy_file(source_path("examples/paper/table4-runs-10-14-exchanged.csv"), dir_ / "d.csv");
    model_ = (dir_ / "m.json").string();
    auto r = run_cli("fit --data '" + (dir_ / "d.csv").string() +
                     "' --response sample --factors-columns Kp,Cp,Kg,Cg --reduce backward -o '" +
                     model_ + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    fs::remove(dir_ / "d.csv");
  }
  void TearDown() override { fs::remove_all(dir_); }
  Json predict_json(const std::string& args) {
    auto r = run_cli("predict --model '" + model_ + "' " + args + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return Json::parse(r.out);
  }
  fs::path dir_;
  std::string model_;
};

TEST_F(PredictCli, PointFromTheModelFileAlone) {
  const Json j = predict_json("--at 'Kp=40,Cp=700,Kg=20,Cg=500'");
  const auto& p = j.at("predictions").at(0);
  // The reduced sample model's actual-unit equation (examples/paper/analysis.md) at this
  // point, evaluated independently here.
  const double Kp = 40, Cp = 700, Kg = 20, Cg = 500;
  const Json m = Json::parse(slurp(model_));
  const auto& terms = m["equation_actual"]["terms"];
  const auto& coef = m["equation_actual"]["coefficients"];
  double y = 0;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const std::string n = terms[t];
    double v = 1;
    if (n == "Kp") v = Kp;
    if (n == "Cp") v = Cp;
    if (n == "Kg") v = Kg;
    if (n == "Cg") v = Cg;
    if (n == "Kp:Cp") v = Kp * Cp;
    if (n == "Kp^2") v = Kp * Kp;
    if (n == "Cp^2") v = Cp * Cp;
    y += coef[t].get<double>() * v;
  }
  // Coded and actual forms are the same polynomial: agreement to rounding of ~1e-12 relative.
  EXPECT_NEAR(p["mean"].get<double>(), y, 1e-9 * std::abs(y));
  EXPECT_GT(p["se_fit"].get<double>(), 0);
  EXPECT_EQ(p["df"].get<double>(), 22);
  EXPECT_LT(p["ci"][0].get<double>(), p["mean"].get<double>());
  EXPECT_LT(p["pi"][0].get<double>(), p["ci"][0].get<double>());
  EXPECT_FALSE(p["outside_region"].get<bool>());
}

TEST_F(PredictCli, OneSidedUpperBoundIsTheTwoSidedBoundAtTwiceTheTail) {
  const Json one = predict_json("--at 'Kp=40,Cp=700,Kg=20,Cg=500' --sides upper --level 0.975");
  const Json two = predict_json("--at 'Kp=40,Cp=700,Kg=20,Cg=500' --level 0.95");
  const auto& a = one["predictions"][0];
  const auto& b = two["predictions"][0];
  EXPECT_TRUE(a["ci"][0].is_null());  // -inf: no lower bound on a one-sided upper interval
  EXPECT_NEAR(a["ci"][1].get<double>(), b["ci"][1].get<double>(), 1e-9);
  EXPECT_NEAR(a["pi"][1].get<double>(), b["pi"][1].get<double>(), 1e-9);
  EXPECT_EQ(one["sides"], "upper");
}

TEST_F(PredictCli, OutsideTheDesignRegionIsFlagged) {
  const Json j =
      predict_json("--at 'Kp=150,Cp=700,Kg=20,Cg=500' --at 'Kp=100,Cp=1000,Kg=50,Cg=800'");
  EXPECT_TRUE(j["predictions"][0]["outside_region"].get<bool>());
  EXPECT_NE(j["predictions"][0]["outside_reason"].get<std::string>().find("Kp"), std::string::npos);
  // Inside every factor's range but beyond the CCD's sphere (a corner of the axial box).
  EXPECT_TRUE(j["predictions"][1]["outside_region"].get<bool>());
}

TEST_F(PredictCli, BatchFromCsv) {
  std::ofstream(dir_ / "pts.csv") << "label,Kp,Cp,Kg,Cg\na,40,700,20,500\nb,50.5,600,27.5,600\n";
  const auto out = dir_ / "pred.csv";
  auto r = run_cli("predict --model '" + model_ + "' --data '" + (dir_ / "pts.csv").string() +
                   "' -o '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = slurp(out);
  EXPECT_TRUE(
      csv.starts_with("label,Kp,Cp,Kg,Cg,mean,se_fit,ci_low,ci_high,pi_low,pi_high,"
                      "outside_region\n"))
      << csv;
  EXPECT_EQ(line_count(csv), 3);
  const Json j = predict_json("--at 'Kp=40,Cp=700,Kg=20,Cg=500'");
  char want[64];
  std::snprintf(want, sizeof want, "a,40,700,20,500,%.6g,",
                j["predictions"][0]["mean"].get<double>());
  EXPECT_NE(csv.find(want), std::string::npos) << csv;
}

TEST_F(PredictCli, BadInputIsOneLineAndExitCode2) {
  Json bad = Json::parse(slurp(model_));
  bad["schema_version"] = 99;
  std::ofstream(dir_ / "v99.json") << bad.dump();
  std::ofstream(dir_ / "pts.csv") << "Kp,Cp,Kg\n40,700,20\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--model '" + model_ + "' --at 'Kp=40,Cp=700,Kg=20'", "missing factor 'Cg'"},
      {"--model '" + model_ + "' --at 'Kp=40,Cp=7o0,Kg=20,Cg=500'", "'7o0' is not a finite number"},
      {"--model '" + model_ + "' --at 'Kp=40,Cp=700,Kg=20,Cg=500,Zz=1'", "unknown factor 'Zz'"},
      {"--model '" + (dir_ / "v99.json").string() + "' --at 'Kp=40,Cp=700,Kg=20,Cg=500'",
       "unsupported schema_version 99"},
      {"--model '" + model_ + "' --data '" + (dir_ / "pts.csv").string() + "' -o '" +
           (dir_ / "never.csv").string() + "'",
       "column 'Cg'"},
  };
  for (const auto& [args, expect] : cases) {
    auto r = run_cli("predict " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "never.csv"));
}

}  // namespace
}  // namespace icedrill::testing
