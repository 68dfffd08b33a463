// `icedrill select` end to end on a constructed case: synthetic response-surface models with
// known coefficients and covariance, and a user materials file whose equivalent C_g values
// are chosen so that the expected order and the extrapolations are known by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace {

using icedrill::testing::run_cli;
using Json = nlohmann::json;

// Paper coding: Kp 50.5 ± 24.75, Cp 600 ± 200, Kg 27.5 ± 11.25, Cg 600 ± 100 (coded ±1),
// fitted region the CCD's ±2 box and radius-2 ball. Linear model, covariance 0.5·I, σ² = 4,
// 10 residual df.
std::string model_json(const std::string& response, const std::vector<double>& coef) {
  Json m = {{"schema_version", 1},
            {"kind", "icedrill.response_surface"},
            {"response", response},
            {"factors",
             {{{"name", "Kp"}, {"unit", "W/(m K)"}, {"center", 50.5}, {"half_range", 24.75}},
              {{"name", "Cp"}, {"unit", "J/(kg K)"}, {"center", 600}, {"half_range", 200}},
              {{"name", "Kg"}, {"unit", "W/(m K)"}, {"center", 27.5}, {"half_range", 11.25}},
              {{"name", "Cg"}, {"unit", "J/(kg K)"}, {"center", 600}, {"half_range", 100}}}},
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

// Materials: equivalent C_g = ρc / 7850.
//   cool  k 10,  ρc/7850 = 500  → coded (Kg, Cg) = (−1.5556, −1)
//   mid   k 27.5, ρ 3925, c 1200 → C_g eq 600 → (0, 0): c alone is outside 400–800 but ρc is not
//   warm  k 45,  C_g eq 700     → (+1.5556, +1)
//   hot   k 60                  → Kg coded 2.89: outside the box
//   light k 5, ρ 2000, c 900    → C_g eq 229.3: outside the box (and the coldest of all)
const char* kMaterials = R"({
  "schema_version": 1,
  "materials": [
    {"id": "cool", "density": 7850, "conductivity": 10, "specific_heat": 500, "source": "test"},
    {"id": "mid", "density": 3925, "conductivity": 27.5, "specific_heat": 1200, "source": "test"},
    {"id": "warm", "density": 7850, "conductivity": 45, "specific_heat": 700, "source": "test"},
    {"id": "hot", "density": 7850, "conductivity": 60, "specific_heat": 600, "source": "test"},
    {"id": "light", "density": 2000, "conductivity": 5, "specific_heat": 900, "source": "test"}
  ]})";

// Concatenation by appending: GCC 12 raises a false -Wrestrict on "literal" + std::string&&.
template <class... A>
std::string cat(const A&... parts) {
  std::string s;
  (s += ... += parts);
  return s;
}

constexpr double kT975df10 = 2.2281388519649385;  // scipy.stats.t.ppf(0.975, 10)

class SelectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = icedrill::testing::temp_dir("select");
    // sample: T = −150 − 8 Kp − 5 Cp + 6 Kg + 3 Cg (coded); bit: −100 − 10 Kp + 20 Kg − 2 Cg.
    std::ofstream(dir_ / "sample.json") << model_json("sample_c@80s", {-150, -8, -5, 6, 3});
    std::ofstream(dir_ / "bit.json") << model_json("bit_c@80s", {-100, -10, 0, 20, -2});
    std::ofstream(dir_ / "mats.json") << kMaterials;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string p(const std::string& f) const { return cat("'", (dir_ / f).string(), "'"); }
  std::string base() const {
    return cat("select -m ", p("bit.json"), " -m ", p("sample.json"),
               " --soil Kp=50.5,Cp=600 --materials ", p("mats.json"),
               " --only cool,mid,warm,hot,light");
  }
  std::filesystem::path dir_;
};

TEST_F(SelectCli, RanksTheConstructedCaseAndFlagsExtrapolations) {
  const auto r = run_cli(cat(base(), " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  // The sample model ranks (its response mentions "sample"), even though it is given second.
  EXPECT_EQ(j["ranked_by"], "sample_c@80s");
  EXPECT_NE(j["equivalent_cg_note"].get<std::string>().find("7850"), std::string::npos);
  const auto& m = j["materials"];
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0]["material"], "cool");
  EXPECT_EQ(m[0]["rank"], 1);
  EXPECT_EQ(m[1]["material"], "mid");
  EXPECT_EQ(m[1]["rank"], 2);
  EXPECT_EQ(m[2]["material"], "warm");
  EXPECT_EQ(m[2]["rank"], 3);
  // Extrapolations last, unranked, each with its reason, whatever their margin.
  for (int i = 3; i < 5; ++i) {
    EXPECT_TRUE(m[i]["rank"].is_null());
    EXPECT_TRUE(m[i]["extrapolation"].get<bool>());
    ASSERT_FALSE(m[i]["outside"].empty());
  }
  EXPECT_EQ(m[3]["material"], "light");  // largest margin of all, still not ranked
  EXPECT_NE(m[3]["outside"][0].get<std::string>().find("Cg"), std::string::npos);
  EXPECT_NE(m[4]["outside"][0].get<std::string>().find("Kg"), std::string::npos);
  EXPECT_GT(m[3]["models"][1]["margin"]["margin"].get<double>(),
            m[0]["models"][1]["margin"]["margin"].get<double>());
  // "mid": equivalent C_g from ρc, not from c.
  EXPECT_DOUBLE_EQ(m[1]["equivalent_cg"].get<double>(), 600.0);

  // Hand computation for each ranked material on the sample model (soil at the centre):
  // mean = −150 + 6 Kg_c + 3 Cg_c, se² = 0.5 (1 + Kg_c² + Cg_c²), upper = mean + t·√(4 + se²),
  // margin = −70 − upper.
  const double kg[3] = {(10 - 27.5) / 11.25, 0, (45 - 27.5) / 11.25};
  const double cg[3] = {-1, 0, 1};
  for (int i = 0; i < 3; ++i) {
    const auto& s = m[i]["models"][1];
    ASSERT_EQ(s["response"], "sample_c@80s");
    const double mean = -150 + 6 * kg[i] + 3 * cg[i];
    const double se2 = 0.5 * (1 + kg[i] * kg[i] + cg[i] * cg[i]);
    const double upper = mean + kT975df10 * std::sqrt(4 + se2);
    // Printed JSON keeps ~15 digits; the t quantile from GSL agrees with scipy to ~1e-12.
    EXPECT_NEAR(s["mean"].get<double>(), mean, 1e-9) << i;
    EXPECT_NEAR(s["se_fit"].get<double>(), std::sqrt(se2), 1e-9) << i;
    EXPECT_NEAR(s["margin"]["upper_bound"].get<double>(), upper, 1e-9) << i;
    EXPECT_NEAR(s["margin"]["margin"].get<double>(), -70 - upper, 1e-9) << i;
    EXPECT_DOUBLE_EQ(s["margin"]["upper_bound"].get<double>(), s["pi"][1].get<double>());
  }
}

TEST_F(SelectCli, HumanTableSaysHowMaterialsEnterAndMarksExtrapolations) {
  const auto r = run_cli(base());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Equivalent C_g = rho*c / 7850"), std::string::npos);
  EXPECT_NE(r.out.find("EXTRAPOLATION, not ranked"), std::string::npos);
  EXPECT_NE(r.out.find("conditional on the surrogate's error model"), std::string::npos);
}

TEST_F(SelectCli, RankByTheBitModel) {
  // bit: −100 + 20 Kg_c − 2 Cg_c → cool (−129.1), mid (−100), warm (−70.9).
  const auto r = run_cli(cat(base(), " --rank-by bit_c@80s --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["ranked_by"], "bit_c@80s");
  EXPECT_EQ(j["materials"][0]["material"], "cool");
  EXPECT_EQ(j["materials"][2]["material"], "warm");
}

TEST_F(SelectCli, BuiltInTableRanksAndFlagsTitaniumAndAluminium) {
  const auto r = run_cli(cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  bool saw_ti = false, saw_al = false, saw_ss = false;
  for (const auto& m : j["materials"]) {
    // Ti-6Al-4V: ρc/7850 = 4430·526.3/7850 = 297 < 400; Al 7075: k 130 > 50.
    if (m["material"] == "ti-6al-4v") {
      saw_ti = true;
      EXPECT_TRUE(m["extrapolation"].get<bool>());
      EXPECT_NEAR(m["equivalent_cg"].get<double>(), 4430 * 526.3 / 7850, 1e-9);
    }
    if (m["material"] == "al-7075-t6") saw_al = m["extrapolation"].get<bool>();
    if (m["material"] == "ss304") saw_ss = !m["extrapolation"].get<bool>() && m["rank"].is_number();
  }
  EXPECT_TRUE(saw_ti);
  EXPECT_TRUE(saw_al);
  EXPECT_TRUE(saw_ss);
}

TEST_F(SelectCli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const std::string out = (dir_ / "report.json").string();
  std::ofstream(dir_ / "broken.json") << R"({"schema_version": 1, "materials": [{"id": "x"}]})";
  const std::vector<std::string> bad = {
      cat("select -m ", p("missing.json"), " --soil Kp=50.5,Cp=600"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5"),
      cat("select -m ", p("sample.json"), " --soil Kp=abc,Cp=600"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600,Kg=20"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --only unobtainium"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --only ss304,SS304"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --materials ", p("broken.json")),
      cat("select -m ", p("sample.json"),
          " --soil Kp=50.5,Cp=600 --threshold-c -80 --ice-loss 1% --exposure 1h"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --ice-loss 1%"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --ice-loss 150% --exposure 1h"),
      cat("select -m ", p("sample.json"),
          " --soil Kp=50.5,Cp=600 --ice-loss 1% --exposure '1 week'"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --k-factor Kx"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --rank-by nothing"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --bound upper"),
      cat("select -m ", p("sample.json"), " --soil Kp=50.5,Cp=600 --level 1.5"),
      "select --soil Kp=50.5,Cp=600",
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
