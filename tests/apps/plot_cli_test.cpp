// `icedrill plot` through the real binary: PNG and SVG images with their CSV beside them, and
// a missing gnuplot (one line naming the package; the CSV complete; no image, no temporaries).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "support/cli.h"

namespace icedrill::testing {
namespace {

namespace fs = std::filesystem;

bool have_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

class PlotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("plot-cli");
    model_ = (dir_ / "m.json").string();
    auto r = run_cli(
        "fit --data '" + source_path("examples/paper/table4-runs-10-14-exchanged.csv") +
        "' --response sample --factors-columns Kp,Cp,Kg,Cg --reduce backward -o '" + model_ + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  void TearDown() override {
    ::unsetenv("ICEDRILL_GNUPLOT");
    fs::remove_all(dir_);
  }
  // Files in the folder other than the model: catches leftover temporaries.
  std::vector<std::string> listing() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename() != "m.json") v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  fs::path dir_;
  std::string model_;
};

TEST_F(PlotCli, PngAndSvgWithTheirData) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed (apt-get install gnuplot-nox)";
  auto r = run_cli("plot contour --model '" + model_ + "' --x Kp --y Cp --points 21 -o '" +
                   (dir_ / "c.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string png = slurp(dir_ / "c.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string csv = slurp(dir_ / "c.csv");
  EXPECT_TRUE(csv.starts_with("Kp,Cp,sample\n"));
  EXPECT_EQ(line_count(csv), 1 + 21 * 21);
  r = run_cli("plot effects --points 101 --model '" + model_ + "' -o '" +
              (dir_ / "e.svg").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"Kp", "Cp", "Kg", "Cg"}) {
    const std::string svg = slurp(dir_ / ("e-" + std::string(f) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    const std::string data = slurp(dir_ / ("e-" + std::string(f) + ".csv"));
    EXPECT_TRUE(data.starts_with(std::string(f) + ",mean,ci_low,ci_high\n")) << data.substr(0, 80);
    EXPECT_EQ(line_count(data), 102);
  }
  for (const char* k : {"perturbation", "pred-vs-actual", "residuals"}) {
    r = run_cli("plot " + std::string(k) + " --model '" + model_ + "' -o '" +
                (dir_ / (std::string(k) + ".png")).string() + "'");
    EXPECT_EQ(r.exit_code, 0) << k << ": " << r.err;
  }
  r = run_cli("plot surface --model '" + model_ + "' --x Kp --y Kg -o '" +
              (dir_ / "s.svg").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const auto& name : listing()) EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
}

TEST_F(PlotCli, MissingGnuplotIsOneLineAndLeavesTheCompleteCsv) {
  ::setenv("ICEDRILL_GNUPLOT", (dir_ / "no-such-gnuplot").c_str(), 1);
  auto r =
      run_cli("plot residuals --model '" + model_ + "' -o '" + (dir_ / "r.png").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("apt-get install gnuplot-nox"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "r.png"));
  EXPECT_EQ(listing(), std::vector<std::string>{"r.csv"});
  // Complete: header plus one row per run of the fit.
  const std::string csv = slurp(dir_ / "r.csv");
  EXPECT_TRUE(csv.starts_with("run,student_external,zero\n"));
  EXPECT_EQ(line_count(csv), 31);
}

TEST_F(PlotCli, BadRequests) {
  for (const std::string& args :
       {std::string("contour --x Kp"), std::string("contour --x Kp --y Zz"),
        std::string("sideways"), std::string("effects --factor Kp -o x.pdf")}) {
    const std::string out =
        args.find(" -o ") == std::string::npos ? " -o '" + (dir_ / "f.png").string() + "'" : "";
    auto r = run_cli("plot " + args + " --model '" + model_ + "'" + out);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace icedrill::testing
