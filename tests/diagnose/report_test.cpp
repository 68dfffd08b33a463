// The report files: diagnosis.json with the verdict and improvement, report.md for people,
// figure.csv with the figure's columns (and figure.png when gnuplot is installed).
#include "icedrill/diagnose/report.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "icedrill/core/csv.h"
#include "icedrill/core/plot.h"
#include "lumped_simulator.h"
#include "support/cli.h"
#include "synthetic_recording.h"

namespace icedrill::diagnose {
namespace {

TEST(Report, FullDiagnosisWritesJsonMarkdownAndFigure) {
  testing::LumpedSimulator sim;
  SimSettings hidden;
  hidden.enable_terms = {"sensor_lag"};
  hidden.values["heat.sensor_lag.time_constant_s"] = 8.0;
  const Recording rec = testing::make_recording(testing::truth_run(hidden, 4), 4);
  const Attribution a =
      attribute(rec, sim, select_candidates(default_candidate_library(), "sensor_lag,convection"));
  const DiagnosisReport r = make_report(rec, a);
  EXPECT_EQ(r.json["verdict"], "missing_physics");
  EXPECT_EQ(r.json["named"], "sensor_lag");
  EXPECT_EQ(r.json["schema_version"], 1);
  EXPECT_GT(r.json["improvement"]["rmse_ratio"].get<double>(), 3.0);
  EXPECT_NE(r.markdown.find("**Verdict: missing_physics** — sensor_lag"), std::string::npos);
  EXPECT_NE(r.markdown.find("heat.sensor_lag.time_constant_s"), std::string::npos);

  const auto dir = icedrill::testing::temp_dir("diag-report");
  const std::string note = write_report(dir / "out", r);
  const core::CsvTable fig = core::read_csv((dir / "out" / "figure.csv").string());
  ASSERT_EQ(fig.rows.size(), rec.size());
  for (const char* col : {"time_s", "bit_recording_c", "bit_baseline_c", "bit_refit_c",
                          "bit_residual_c", "bit_window", "sample_refit_c"}) {
    EXPECT_TRUE(fig.find_column(col).has_value()) << col;
  }
  // The refit column is the fitted curve with its offset: close to the recording (noise sd
  // ≈ 0.1 K; 1 K is far outside the noise and far inside the baseline's mismatch).
  const auto refit = fig.numbers("bit_refit_c"), recd = fig.numbers("bit_recording_c");
  for (std::size_t i = 0; i < refit.size(); ++i) EXPECT_NEAR(refit[i], recd[i], 1.0);
  const auto json = core::read_json_file((dir / "out" / "diagnosis.json").string());
  EXPECT_EQ(json["verdict"], "missing_physics");
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "report.md"));
  if (!core::find_gnuplot().empty()) {
    EXPECT_TRUE(note.empty()) << note;
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / "figure.png"));
  } else {
    EXPECT_NE(note.find("no figure.png"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

// A group answer lists its members in the verdict line, the best fit first.
TEST(Report, AGroupAnswerListsItsMembers) {
  testing::LumpedSimulator sim;
  SimSettings hidden;
  hidden.values["heat.contact_conduction.real_shear_modulus"] = 1e9;
  const Recording rec = testing::make_recording(testing::truth_run(hidden, 1), 1);
  const Attribution a =
      attribute(rec, sim,
                select_candidates(default_candidate_library(),
                                  "contact_conductance,soil_conductivity,convection"));
  ASSERT_EQ(a.named, "bit_conductance") << a.reason;
  ASSERT_EQ(a.members.size(), 2u);
  const DiagnosisReport r = make_report(rec, a);
  const std::string line = "**Verdict: missing_physics** — bit_conductance (members " +
                           a.members[0] + ", " + a.members[1] + "; the best fit first)";
  EXPECT_NE(r.markdown.find(line), std::string::npos) << r.markdown.substr(0, 400);
  EXPECT_EQ(a.members[0], a.best()->name);
}

}  // namespace
}  // namespace icedrill::diagnose
