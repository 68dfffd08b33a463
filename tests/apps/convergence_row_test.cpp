// examples/paper/convergence/row-summary.py: the convergence table's row of a campaign set
// beside the calibrated CCD (docs/validation.md, "Convergence table"). Checked on the
// reference itself (every difference zero) and on a copy with known shifts.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.h"

namespace {

using icedrill::testing::CliResult;
using icedrill::testing::run_python;
using icedrill::testing::shell_word;
using icedrill::testing::source_path;
using icedrill::testing::temp_dir;

const char* const kScript = "examples/paper/convergence/row-summary.py";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  return cells;
}

// The reference's results.csv with every bit temperature +0.5 K, sample -0.25 K, torque
// x 1.02 and frictional heat x 0.97.
std::filesystem::path shifted_copy(const std::filesystem::path& dir) {
  std::ifstream in(source_path("examples/paper/results-gr/results.csv"));
  std::ofstream out(dir / "results.csv");
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  const auto header = split(line);
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const auto bit = col("bit_c@80s"), sample = col("sample_c@80s"), torque = col("mean_torque_nm"),
             heat = col("frictional_heat_j");
  while (std::getline(in, line)) {
    auto cells = split(line);
    auto bump = [&](std::size_t i, double add, double factor) {
      std::ostringstream v;
      v.precision(17);
      v << std::stod(cells[i]) * factor + add;
      cells[i] = v.str();
    };
    bump(bit, 0.5, 1.0);
    bump(sample, -0.25, 1.0);
    bump(torque, 0.0, 1.02);
    bump(heat, 0.0, 0.97);
    for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
    out << "\n";
  }
  return dir / "results.csv";
}

class ConvergenceRow : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!icedrill::testing::have_python3())
      GTEST_SKIP() << "python3 not installed (scripts/install-deps.sh installs it with the peers)";
    dir_ = temp_dir("convergence-row");
  }
  std::filesystem::path dir_;
};

TEST_F(ConvergenceRow, TheReferenceAgainstItselfDiffersByNothing) {
  const std::string ref = shell_word(source_path("examples/paper/results-gr/results.csv"));
  const CliResult r = run_python(kScript, ref + " " + ref + " reference");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["row"], "reference");
  // The calibrated CCD's G_r* (docs/validation.md): 63.1 MPa.
  EXPECT_NEAR(j["gr_star_pa"].get<double>(), 63.1e6, 0.05e6);
  EXPECT_NEAR(j["row_figures"]["bit_c_at_gr_star"].get<double>(), -123.02, 1e-9);
  for (const auto& [k, v] : j["row_minus_reference"].items()) EXPECT_EQ(v.get<double>(), 0.0) << k;
}

TEST_F(ConvergenceRow, AKnownShiftComesOutAsThatShift) {
  const auto row = shifted_copy(dir_);
  const CliResult r = run_python(kScript, shell_word(row.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto d = nlohmann::json::parse(r.out)["row_minus_reference"];
  // The interpolation is linear in the lanes' values, so a constant shift passes through it.
  EXPECT_NEAR(d["bit_c_at_gr_star"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(d["sample_c_at_gr_star"].get<double>(), -0.25, 1e-9);
  EXPECT_NEAR(d["bit_c_at_3gpa"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(d["sample_c_at_3gpa"].get<double>(), -0.25, 1e-9);
  EXPECT_NEAR(d["mean_torque_percent"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(d["drive_work_j"].get<double>(), 0.0, 1e-12);
  // A warmer bit crosses the paper's -123.02 C at another modulus: the row's own G_r* moves.
  EXPECT_GT(std::abs(d["own_gr_star_pa"].get<double>()), 1e5);

  const CliResult md = run_python(kScript, "--markdown " + shell_word(row.string()));
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_NE(md.out.find("(+0.50)"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("(-0.25)"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("+2.0 %"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("-3.0 %"), std::string::npos) << md.out;
}

TEST_F(ConvergenceRow, BadInputExitsTwoWithOneLine) {
  const CliResult missing = run_python(kScript, shell_word((dir_ / "none.csv").string()));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(icedrill::testing::line_count(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("not found"), std::string::npos) << missing.err;

  std::ofstream(dir_ / "wrong.csv") << "a,b\n1,2\n";
  const CliResult wrong = run_python(kScript, shell_word((dir_ / "wrong.csv").string()));
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_EQ(icedrill::testing::line_count(wrong.err), 1) << wrong.err;
  EXPECT_TRUE(wrong.out.empty());
}

}  // namespace
