// `icedrill demo --quick` (the hidden test length: 0.05 s of drilling) end to end: the folder
// holds the report, the campaign's results, both models, prediction and ranking, and figures,
// and the report carries real numbers taken from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "icedrill/core/csv.h"
#include "icedrill/core/json_io.h"
#include "icedrill/core/plot.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace itest = icedrill::testing;

TEST(DemoCli, QuickDemoWritesTheReportAndItsFiles) {
  const fs::path dir = itest::temp_dir("demo") / "out";
  const auto r = itest::run_cli("demo --quick --threads 1 --json -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sum = core::parse_json(r.out);
  EXPECT_EQ(sum["campaign"]["runs"].get<int>(), 1);   // the whole CCD is one mechanical run
  EXPECT_EQ(sum["campaign"]["rows"].get<int>(), 38);  // 30 CCD rows + 8 curve rows
  for (const char* f :
       {"report.md", "scenario.json", "design.csv", "campaign/results.csv", "campaign/run-000.h5",
        "ccd-results.csv", "bit-model.json", "sample-model.json", "fit-bit.txt", "fit-sample.txt",
        "predict.txt", "select.txt"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto ccd = core::read_csv((dir / "ccd-results.csv").string());
  EXPECT_EQ(ccd.rows.size(), 30u);
  const double bit = sum["centre"]["bit_c@0.05s"].get<double>();
  // The drill starts at -115 °C in a -180 °C bed: its reading stays between the two.
  EXPECT_GT(bit, -180.0);
  EXPECT_LT(bit, -115.0 + 1e-6);
  const std::string report = itest::slurp(dir / "report.md");
  // The report states the reductions and quotes the campaign's centre-point value.
  EXPECT_NE(report.find("shear modulus"), std::string::npos);
  char b[40];
  std::snprintf(b, sizeof b, "bit %.5g °C", bit);
  EXPECT_NE(report.find(b), std::string::npos) << b;
  EXPECT_NE(report.find("margin"), std::string::npos);
  EXPECT_NE(report.find("P(T"), std::string::npos);  // predict's exceedance / survival lines
  std::string lower = report;
  for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  EXPECT_NE(lower.find("ti-6al-4v"), std::string::npos);  // the ranking names materials
  // Figures, when gnuplot is there (the CSV beside each is written either way).
  EXPECT_TRUE(fs::exists(dir / "figures" / "timeline-ice-loss.csv"));
  EXPECT_TRUE(fs::exists(dir / "figures" / "curve-bit-Kp.csv"));
  if (!core::find_gnuplot().empty()) {
    EXPECT_TRUE(fs::exists(dir / "figures" / "timeline-temperature.png"));
    EXPECT_TRUE(fs::exists(dir / "figures" / "curve-sample-Cg.png"));
    EXPECT_NE(report.find("figures/effects-sample"), std::string::npos);
  }
  // A second demo into the same, now non-empty folder is refused and changes nothing.
  const auto again = itest::run_cli("demo --quick -o '" + dir.string() + "'");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_EQ(itest::slurp(dir / "report.md"), report);
  fs::remove_all(dir.parent_path());
}

// A demo folder that is a file, or a non-empty folder, is refused with one line and exit
// code 2 before any work, and the file is left as it was.
TEST(DemoCli, AnOutputThatIsAFileOrAFullFolderIsRefused) {
  const fs::path dir = itest::temp_dir("demo-bad");
  { std::ofstream(dir / "a-file") << "keep"; }
  for (const fs::path& out : {dir / "a-file", dir}) {
    const auto r = itest::run_cli("demo --quick --threads 1 -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("icedrill: error:"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal failure"), std::string::npos) << r.err;
  }
  std::ifstream in(dir / "a-file");
  std::string kept;
  in >> kept;
  EXPECT_EQ(kept, "keep");
  fs::remove_all(dir);
}
