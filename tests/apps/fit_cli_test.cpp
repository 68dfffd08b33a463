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

TEST(FitCli, HelpHasExamples) {
  auto r = run_cli("fit --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
}

}  // namespace
}  // namespace icedrill::testing
