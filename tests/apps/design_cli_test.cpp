// `icedrill design` through the real binary: the paper's example, JSON output, augmenting,
// --help with examples, and bad input (one error line, exit code 2, no output file).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "icedrill/core/csv.h"
#include "icedrill/core/json_io.h"
#include "support/cli.h"

namespace {

namespace fs = std::filesystem;
using icedrill::testing::line_count;
using icedrill::testing::run_cli;
using icedrill::testing::source_path;

// Shell-quotes a path. Built with += : GCC 12's -Wrestrict misfires on "'" + std::string.
std::string quote(const std::string& path) {
  std::string q = "'";
  q += path;
  q += '\'';
  return q;
}

const std::string kPaper = quote(source_path("examples/paper/factors.json"));

class DesignCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = icedrill::testing::temp_dir(
        std::string("design-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string file(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return quote(p.string());
  }
  std::string out_path() const { return (dir_ / "design.csv").string(); }

  // Runs a command that must fail on bad input and checks the error contract.
  std::string expect_bad_input(const std::string& args) {
    const auto r = run_cli(args + " -o '" + out_path() + "'");
    EXPECT_EQ(r.exit_code, 2) << args << "\nstderr: " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0U) << r.err;
    // what, where, what to do: at least three comma-separated parts.
    EXPECT_GE(std::count(r.err.begin(), r.err.end(), ','), 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out_path())) << "output file left behind by: " << args;
    return r.err;
  }

  fs::path dir_;
};

TEST_F(DesignCli, PaperExampleWritesThirtyRuns) {
  const auto r = run_cli("design ccd --factors " + kPaper + " --alpha rotatable --center 6 -o '" +
                         out_path() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("30 runs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alpha = 2 (rotatable)"), std::string::npos) << r.out;
  const auto t = icedrill::core::read_csv(out_path());
  EXPECT_EQ(t.rows.size(), 30U);
  EXPECT_EQ(t.header.size(), 12U);
  EXPECT_EQ(t.header[4], "Kp");
  EXPECT_EQ(t.header[11], "Cg_coded");
  // Same command, CSV on stdout, is the same table.
  const auto s = run_cli("design ccd --factors " + kPaper + " --alpha rotatable --center 6");
  ASSERT_EQ(s.exit_code, 0);
  EXPECT_EQ(s.out, icedrill::testing::slurp(out_path()));
}

TEST_F(DesignCli, JsonOutput) {
  const auto r = run_cli("design ccd --factors " + kPaper + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = icedrill::core::parse_json(r.out, "stdout");
  EXPECT_EQ(j["design"], "ccd");
  EXPECT_EQ(j["alpha"], 2.0);
  EXPECT_EQ(j["factors"].size(), 4U);
  ASSERT_EQ(j["runs"].size(), 30U);
  for (const char* key : {"std_order", "run_order", "block", "point_type", "coded", "actual"}) {
    EXPECT_TRUE(j["runs"][0].contains(key)) << key;
  }
  const auto f = run_cli("design fractional --factors " + kPaper + " --generators D=ABC --json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto fj = icedrill::core::parse_json(f.out, "stdout");
  EXPECT_EQ(fj["alias_structure"]["resolution"], 4);
  EXPECT_EQ(fj["alias_structure"]["aliases"]["A"][0], "BCD");
  EXPECT_EQ(fj.count("alpha"), 0U);  // alpha only where it applies
}

TEST_F(DesignCli, EachDesignRuns) {
  const std::string six = file("six.json", R"({"schema_version": 1, "factors": [
      {"name": "a", "low": 0, "high": 1}, {"name": "b", "low": 0, "high": 1},
      {"name": "c", "low": 0, "high": 1}, {"name": "d", "low": 0, "high": 1},
      {"name": "e", "low": 0, "high": 1}, {"name": "f", "low": 0, "high": 1}]})");
  struct Case {
    std::string args;
    std::size_t runs;
  };
  const Case cases[] = {
      {"factorial --factors " + kPaper + " --levels 3", 81},
      {"fractional --factors " + six + " --resolution 4", 16},
      {"bbd --factors " + six, 54},
      {"lhs --factors " + six + " --runs 17 --method random", 17},
      {"ccd --factors " + six + " --resolution 5 --type face --center 2", 32 + 12 + 2},
  };
  for (const auto& c : cases) {
    const auto r = run_cli("design " + c.args);
    ASSERT_EQ(r.exit_code, 0) << c.args << ": " << r.err;
    EXPECT_EQ(icedrill::core::parse_csv(r.out, "stdout").rows.size(), c.runs) << c.args;
  }
}

TEST_F(DesignCli, AugmentFactorialToCcdAndFoldOver) {
  const std::string cube = (dir_ / "cube.csv").string();
  ASSERT_EQ(
      run_cli("design factorial --factors " + kPaper + " --center 4 -o '" + cube + "'").exit_code,
      0);
  const auto r = run_cli("design augment --design '" + cube + "' --factors " + kPaper +
                         " --add-star --center 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = icedrill::core::parse_json(r.out, "stdout");
  EXPECT_EQ(j["design"], "ccd");
  EXPECT_EQ(j["alpha"], 2.0);
  EXPECT_EQ(j["runs"].size(), 30U);
  EXPECT_EQ(j["blocks"], 2);

  const std::string half = (dir_ / "half.csv").string();
  ASSERT_EQ(
      run_cli("design fractional --factors " + kPaper + " --generators D=ABC -o '" + half + "'")
          .exit_code,
      0);
  const auto f = run_cli("design augment --design '" + half + "' --factors " + kPaper +
                         " --foldover-factor Cg --json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto fj = icedrill::core::parse_json(f.out, "stdout");
  EXPECT_EQ(fj["design"], "factorial");
  EXPECT_EQ(fj["runs"].size(), 16U);
  // Folding all signs of a resolution IV half repeats it: refused.
  expect_bad_input("design augment --design '" + half + "' --factors " + kPaper + " --foldover");
}

TEST_F(DesignCli, HelpHasExamples) {
  for (const std::string sub :
       {"", " factorial", " fractional", " ccd", " bbd", " lhs", " augment"}) {
    const auto r = run_cli("design" + sub + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Examples:"), std::string::npos) << sub;
    EXPECT_NE(r.out.find("icedrill design" + sub), std::string::npos) << sub << "\n" << r.out;
  }
}

TEST_F(DesignCli, MalformedJsonGivesLineAndColumn) {
  const std::string f = file("bad.json",
                             "{\"schema_version\": 1,\n \"factors\": [\n"
                             "  {\"name\": \"A\" \"low\": 0, \"high\": 1}]}\n");
  const std::string err = expect_bad_input("design ccd --factors " + f);
  EXPECT_NE(err.find("malformed JSON"), std::string::npos) << err;
  EXPECT_NE(err.find("bad.json:3:"), std::string::npos) << err;
}

TEST_F(DesignCli, FactorFileErrors) {
  struct Case {
    std::string json;
    std::string expect;
  };
  const Case cases[] = {
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 0}]})", "missing field \"high\""},
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 0, "high": 1},
          {"name": "A", "low": 0, "high": 2}]})",
       "duplicate factor name \"A\""},
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 2, "high": 2},
          {"name": "B", "low": 0, "high": 1}]})",
       "low (2) must be less than high (2)"},
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 3, "high": 2},
          {"name": "B", "low": 0, "high": 1}]})",
       "must be less than high"},
      {R"({"schema_version": 7, "factors": [{"name": "A", "low": 0, "high": 1}]})",
       "unsupported schema_version 7"},
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 0, "high": 1, "units": "K"}]})",
       "unknown key \"units\""},
      {R"({"schema_version": 1, "factors": [{"name": "A", "low": 0, "high": 1e999}]})",
       "number overflow"},
  };
  int i = 0;
  for (const auto& c : cases) {
    std::string name = "f";
    name += std::to_string(i++);
    name += ".json";
    const std::string f = file(name, c.json);
    const std::string err = expect_bad_input("design ccd --factors " + f);
    EXPECT_NE(err.find(c.expect), std::string::npos) << err;
    EXPECT_NE(err.find(".json"), std::string::npos) << "names the file: " << err;
  }
}

TEST_F(DesignCli, DesignOptionErrors) {
  const std::string one =
      file("one.json", R"({"schema_version": 1, "factors": [{"name": "A", "low": 0, "high": 1}]})");
  EXPECT_NE(expect_bad_input("design ccd --factors " + one).find("at least 2 factors"),
            std::string::npos);
  EXPECT_NE(
      expect_bad_input("design bbd --factors " + kPaper.substr(0, 0) + one).find("3 to 7 factors"),
      std::string::npos);
  EXPECT_NE(expect_bad_input("design ccd --factors " + kPaper + " --alpha steep")
                .find("unknown alpha \"steep\""),
            std::string::npos);
  EXPECT_NE(expect_bad_input("design ccd --factors " + kPaper + " --center -1")
                .find("--center must be 0 or more, got -1"),
            std::string::npos);
  EXPECT_NE(expect_bad_input("design fractional --factors " + kPaper + " --generators C=AB,D=AB")
                .find("alias main effects C and D"),
            std::string::npos);
  EXPECT_NE(expect_bad_input("design fractional --factors " + kPaper + " --generators D=B")
                .find("alias main effects B and D"),
            std::string::npos);
  EXPECT_NE(expect_bad_input("design ccd --factors '" + (dir_ / "none.json").string() + "'")
                .find("none.json"),
            std::string::npos);
  expect_bad_input("design lhs --factors " + kPaper + " --runs 1");
  expect_bad_input("design ccd --factors " + kPaper + " --bogus-option");
}

}  // namespace
