// `icedrill fit` through the real binary: the --json contract scripts depend on, the paper's
// Table 4 analyses, and bad input (one line on stderr, exit code 2, no output file).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace icedrill::testing {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

const std::string kPublished = source_path("examples/paper/table4-as-published.csv");
const std::string kExchanged = source_path("examples/paper/table4-runs-10-14-exchanged.csv");

std::string write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

TEST(FitCli, JsonContract) {
  auto r = run_cli("fit --data '" + kPublished +
                   "' --response sample --factors-columns Kp,Cp,Kg,Cg --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_TRUE(j.at("anova").is_array());
  for (const auto& row : j["anova"])
    for (const char* k : {"source", "ss", "df", "ms", "f", "p"}) EXPECT_TRUE(row.contains(k)) << k;
  for (const char* k : {"r2", "adj_r2", "pred_r2", "press", "adeq_precision", "std_dev",
                        "cv_percent", "aicc", "bic"})
    EXPECT_TRUE(j.at("fit").contains(k)) << k;
  EXPECT_EQ(j.at("terms").size(), 15u);
  EXPECT_EQ(j["terms"][0], "Intercept");
  EXPECT_TRUE(j.at("coefficients").at("coded").contains("Kp:Cp"));
  EXPECT_TRUE(j.at("coefficients").at("actual").contains("Kp^2"));
  ASSERT_EQ(j.at("diagnostics").size(), 30u);
  for (const char* k :
       {"run", "residual", "leverage", "student_internal", "student_external", "cooks_d", "dffits"})
    EXPECT_TRUE(j["diagnostics"][0].contains(k)) << k;
  EXPECT_EQ(j["diagnostics"][9]["run"], "10");  // numbered by the data's run column
  // The ANOVA rows for terms use the term names; lack of fit is not applicable here? No:
  // the published data's replicates disagree (run 14), so pure error is not zero.
  bool has_kp2 = false;
  for (const auto& row : j["anova"]) has_kp2 = has_kp2 || row["source"] == "Kp^2";
  EXPECT_TRUE(has_kp2);
  // Flags: runs 10 and 14 with reasons, not run 11.
  bool f10 = false, f14 = false, f11 = false;
  for (const auto& f : j.at("flags")) {
    EXPECT_TRUE(f.contains("kind") && f.contains("message"));
    f10 = f10 || f["run"] == "10";
    f14 = f14 || f["run"] == "14";
    f11 = f11 || f["run"] == "11";
  }
  EXPECT_TRUE(f10);
  EXPECT_TRUE(f14);
  EXPECT_FALSE(f11);
}

// The reference campaign's CCD (one deterministic run, exact replicates): the sample's
// curvature is a note by default, the old swap flag with --plain-run-checks.
TEST(FitCli, SmoothMisfitOfDeterministicDataIsANote) {
  const std::string data = source_path("examples/paper/results/results-calibrated.csv");
  const std::string args = "fit --data '" + data + "' --factors '" +
                           source_path("examples/paper/factors.json") +
                           "' --response sample_c@80s --json";
  for (const bool plain : {false, true}) {
    auto r = run_cli(args + (plain ? " --plain-run-checks" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = Json::parse(r.out);
    const Json& flagged = j.at(plain ? "flags" : "notes");
    EXPECT_EQ(j.at(plain ? "notes" : "flags").size(), 0u) << r.out.substr(0, 300);
    ASSERT_EQ(flagged.size(), 2u);
    for (const auto& f : flagged) {
      EXPECT_TRUE(f["run"] == "14" || f["run"] == "23") << f;
      EXPECT_EQ(f["kind"], plain ? "swapped_responses" : "lack_of_fit");
    }
  }
  auto text = run_cli("fit --data '" + data + "' --factors '" +
                      source_path("examples/paper/factors.json") + "' --response sample_c@80s");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("Run checks: none flagged"), std::string::npos);
  EXPECT_NE(text.out.find("Run notes (not flags): 2"), std::string::npos);
}

TEST(FitCli, ExchangedTable4BackwardKeepsThePaperTerms) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"bit", {"Intercept", "Kp", "Cp", "Kg", "Kp^2", "Kg^2"}},
      {"sample", {"Intercept", "Kp", "Cp", "Kg", "Cg", "Kp:Cp", "Kp^2", "Cp^2"}}};
  for (const auto& [resp, terms] : cases) {
    auto r =
        run_cli("fit --data '" + kExchanged + "' --response " + resp + " --ignore " +
                (resp == "bit" ? "sample" : "bit") + " --reduce backward --alpha-out 0.1 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j["terms"].get<std::vector<std::string>>(), terms) << resp;
    // Pure error is exactly zero after the exchange: lack of fit is not applicable, with
    // the reason, and never an infinite F.
    for (const auto& row : j["anova"]) {
      if (row["source"] == "Lack of Fit") {
        EXPECT_TRUE(row["f"].is_null());
        EXPECT_NE(row["note"].get<std::string>().find("pure error is zero"), std::string::npos);
      }
    }
    EXPECT_TRUE(j["flags"].empty() || resp == "sample") << j["flags"].dump();
  }
}

TEST(FitCli, WritesAModelFileAndHumanReport) {
  const auto dir = temp_dir("fit-cli-model");
  const auto model = (dir / "m.json").string();
  auto r = run_cli("fit --data '" + kExchanged +
                   "' --response bit --factors-columns Kp,Cp,Kg,Cg --reduce backward -o '" + model +
                   "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Final equation in actual units"), std::string::npos);
  EXPECT_NE(r.out.find("Lack of Fit"), std::string::npos);
  const Json m = Json::parse(slurp(model));
  EXPECT_EQ(m["schema_version"], 1);
  EXPECT_EQ(m["terms"].size(), 6u);
  EXPECT_TRUE(m["provenance"]["data_hash"].get<std::string>().starts_with("fnv1a64:"));
  fs::remove_all(dir);
}

struct BadCase {
  std::string name;
  std::string csv;     // data written to d.csv ("" = use the published table)
  std::string args;    // after --data d.csv
  std::string expect;  // part of the message
};

TEST(FitCli, BadInputIsOneLineAndExitCode2) {
  const auto dir = temp_dir("fit-cli-bad");
  const std::string good = "A,B,y\n-1,-1,1\n1,-1,2\n-1,1,3\n1,1,5\n0,0,2.5\n0,0,2.7\n";
  const std::vector<BadCase> cases = {
      {"text response", "A,B,y\n-1,-1,1\n1,-1,abc\n-1,1,3\n1,1,5\n", "--response y",
       "'abc' in column 'y'"},
      {"NaN response", "A,B,y\n-1,-1,1\n1,-1,nan\n-1,1,3\n1,1,5\n", "--response y",
       "not a finite number"},
      {"fewer runs than terms", good, "--response y --model quadratic", "aliased"},
      {"fewer runs than terms (count)", "A,B,y\n-1,-1,1\n1,-1,2\n-1,1,3\n",
       "--response y --model 2fi", "only 3 runs"},
      {"unknown factor in formula", good, "--response y --model 'A + C'", "unknown factor 'C'"},
      {"singular design", "A,B,y\n-1,-1,1\n1,-1,2\n-1,1,3\n1,1,5\n1,1,5.5\n",
       "--response y --model 'A + B + A^2'", "singular design"},
      {"unknown response", good, "--response z", "z"},
      {"bad reduce", good, "--response y --reduce sideways", "unknown reduction"},
  };
  for (const auto& c : cases) {
    const std::string data = write(dir, "d.csv", c.csv);
    const auto out = dir / "m.json";
    fs::remove(out);
    auto r = run_cli("fit --data '" + data + "' " + c.args + " -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << c.name << ": " << r.err;
    EXPECT_TRUE(r.err.starts_with("icedrill: error: ")) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  fs::remove_all(dir);
}

TEST(FitCli, FactorsFileGivesThePapersCoding) {
  auto r = run_cli("fit --data '" + kExchanged + "' --response bit --factors '" +
                   source_path("examples/paper/factors.json") +
                   "' --reduce backward --alpha-out 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["factors"][0]["name"], "Kp");
  EXPECT_EQ(j["factors"][0]["half_range"], 24.75);  // ±1 at 25.75 / 75.25 (α = 2 at 1 / 100)
  EXPECT_EQ(j["factors"][0]["unit"], "W/(m*K)");
  EXPECT_EQ(j["terms"].size(), 6u);
  // VALIDATION.md: refitted bit intercept 15.48 and Kp −1.580 in actual units.
  EXPECT_NEAR(j["coefficients"]["actual"]["Intercept"].get<double>(), 15.48, 0.005);
  EXPECT_NEAR(j["coefficients"]["actual"]["Kp"].get<double>(), -1.580, 0.0005);
}

TEST(FitCli, JsonRowsGiveTheSameFitAsCsv) {
  const auto dir = temp_dir("fit-cli-json");
  const std::string rows =
      "[{\"A\": -1, \"B\": -1, \"y\": 1.0}, {\"A\": 1, \"B\": -1, \"y\": 2.1},"
      " {\"A\": -1, \"B\": 1, \"y\": 3.2}, {\"A\": 1, \"B\": 1, \"y\": 5.0},"
      " {\"A\": 0, \"B\": 0, \"y\": 2.5}, {\"A\": 0, \"B\": 0, \"y\": 2.7}]";
  const auto json = write(dir, "d.json", rows);
  const auto csv =
      write(dir, "d.csv", "A,B,y\n-1,-1,1.0\n1,-1,2.1\n-1,1,3.2\n1,1,5.0\n0,0,2.5\n0,0,2.7\n");
  auto a = run_cli("fit --data '" + json + "' --response y --model linear --json");
  auto b = run_cli("fit --data '" + csv + "' --response y --model linear --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(Json::parse(a.out)["fit"], Json::parse(b.out)["fit"]);
  fs::remove_all(dir);
}

TEST(FitCli, HelpHasExamples) {
  auto r = run_cli("fit --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
}

}  // namespace
}  // namespace icedrill::testing
