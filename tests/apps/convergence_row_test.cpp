// examples/paper/convergence/row-summary.py: the convergence table's row of a campaign set
// beside the calibrated CCD (docs/validation.md, "Convergence table"). Checked on the
// reference itself (every difference zero) and on a copy with known shifts.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.h"

namespace {

using icedrill::testing::slurp;
using icedrill::testing::source_path;
using icedrill::testing::temp_dir;

struct Ran {
  int exit_code;
  std::string out, err;
};

// A path as one shell word.
std::string quoted(const std::string& path) {
  std::string q(1, '\'');
  q += path;
  q += '\'';
  return q;
}

Ran run_script(const std::string& args, const std::filesystem::path& dir) {
  const auto out = dir / "stdout", err = dir / "stderr";
  std::string cmd = "python3 ";
  cmd += quoted(source_path("examples/paper/convergence/row-summary.py"));
  cmd += " " + args;
  cmd += " >" + quoted(out.string());
  cmd += " 2>" + quoted(err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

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
    if (std::system("command -v python3 > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "python3 not installed (scripts/install-deps.sh installs it with the peers)";
    dir_ = temp_dir("convergence-row");
  }
  std::filesystem::path dir_;
};

TEST_F(ConvergenceRow, TheReferenceAgainstItselfDiffersByNothing) {
  const std::string ref = quoted(source_path("examples/paper/results-gr/results.csv"));
  const Ran r = run_script(ref + " " + ref + " reference", dir_);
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
  const Ran r = run_script(quoted(row.string()), dir_);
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

  const Ran md = run_script("--markdown " + quoted(row.string()), dir_);
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_NE(md.out.find("(+0.50)"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("(-0.25)"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("+2.0 %"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("-3.0 %"), std::string::npos) << md.out;
}

TEST_F(ConvergenceRow, BadInputExitsTwoWithOneLine) {
  const Ran missing = run_script(quoted((dir_ / "none.csv").string()), dir_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(icedrill::testing::line_count(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("not found"), std::string::npos) << missing.err;

  std::ofstream(dir_ / "wrong.csv") << "a,b\n1,2\n";
  const Ran wrong = run_script(quoted((dir_ / "wrong.csv").string()), dir_);
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_EQ(icedrill::testing::line_count(wrong.err), 1) << wrong.err;
  EXPECT_TRUE(wrong.out.empty());
}

}  // namespace
