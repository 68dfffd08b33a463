// `icedrill diagnose` on bad input: exit code 2, exactly one `icedrill: error:` line, and no
// output folder written — for every check of docs/recording.md that the issue names, before
// any simulation. Also the lane export and the locate-only CSV mode.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/cli.h"

namespace {

using icedrill::testing::line_count;
using icedrill::testing::run_cli;
using icedrill::testing::source_path;
using icedrill::testing::temp_dir;

std::string write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

// The concealed benchmark's baseline: 1 s of drilling, sensors bit, bit_element, sample,
// element_0..11. Nothing below gets as far as simulating it.
std::string scenario() {
  return source_path("examples/concealed/baseline.json");
}

void expect_refused(const std::string& recording_text, const std::string& needle,
                    const std::string& extra = "") {
  const auto dir = temp_dir("diag-cli");
  const std::string rec = write(dir / "rec.csv", recording_text);
  const auto out = dir / "out";
  const auto r = run_cli("diagnose --recording '" + rec + "' --scenario '" + scenario() + "' -o '" +
                         out.string() + "' " + extra);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(r.out.empty());
}

const std::string kGood = "time_s,bit_c\n0.1,-115\n0.2,-115.01\n0.3,-115.02\n0.4,-115.03\n";

TEST(DiagnoseCli, RefusesNonMonotonicTimes) {
  expect_refused("time_s,bit_c\n0.1,-115\n0.3,-115\n0.2,-115\n0.4,-115\n", "time");
}

TEST(DiagnoseCli, RefusesDuplicateTimes) {
  expect_refused("time_s,bit_c\n0.1,-115\n0.2,-115\n0.2,-115\n0.3,-115\n", "time");
}

TEST(DiagnoseCli, RefusesNonNumericSensorColumn) {
  expect_refused("time_s,bit_c\n0.1,-115\n0.2,warm\n0.3,-115\n0.4,-115\n", "warm");
}

TEST(DiagnoseCli, RefusesRecordingLongerThanTheScenario) {
  expect_refused("time_s,bit_c\n0.5,-115\n1.0,-115\n1.5,-115\n2.0,-115\n", "scenario");
}

TEST(DiagnoseCli, RefusesSensorTheScenarioDoesNotHave) {
  expect_refused("time_s,bit_c,element_40_c\n0.1,-115,-115\n0.2,-115,-115\n0.3,-115,-115\n",
                 "element_40");
}

TEST(DiagnoseCli, RefusesUnitsThatAreNotCelsius) {
  expect_refused("time_s,bit [K]\n0.1,158\n0.2,158\n0.3,158\n", "bit");
  expect_refused("time_s,bit_f\n0.1,-175\n0.2,-175\n0.3,-175\n", "bit_f");
}

TEST(DiagnoseCli, RefusesUnknownCandidateAndForeignRunFile) {
  expect_refused(kGood, "nonsense", "--candidates convection,nonsense");
  // An HDF5 run file is not a stored mechanical trace.
  const auto dir = temp_dir("diag-cli-run");
  const std::string h5 = write(dir / "run.h5", "\x89HDF\r\n\x1a\n and more");
  expect_refused(kGood, "HDF5", "--run '" + h5 + "'");
}

TEST(DiagnoseCli, LocateOnlyAgainstACsvBaseline) {
  const auto dir = temp_dir("diag-cli-base");
  std::string rec = "time_s,bit_c\n", base = "time_s,bit_c\n";
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.01 * k;
    // A 0.5 K step at 0.5 s against noise-free alternation of ±0.01 K.
    rec += std::to_string(t) + "," +
           std::to_string(-115 + (k % 2 ? 0.01 : -0.01) + (t > 0.5 ? 0.5 : 0.0)) + "\n";
    base += std::to_string(t) + ",-115\n";
  }
  const auto out = dir / "out";
  const auto r = run_cli("diagnose --recording '" + write(dir / "rec.csv", rec) + "' --scenario '" +
                         scenario() + "' --baseline '" + write(dir / "base.csv", base) + "' -o '" +
                         out.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"mismatch_located\""), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "diagnosis.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "report.md"));
}

TEST(DiagnoseCli, ExportLanesRefusesAFileWithoutHeat) {
  const auto dir = temp_dir("diag-cli-export");
  const std::string bogus = write(dir / "run.h5", "not hdf5");
  const auto r =
      run_cli("diagnose --export-lanes '" + bogus + "' -o '" + (dir / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

}  // namespace
