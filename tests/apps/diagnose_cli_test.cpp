// `icedrill diagnose` command-line contract: bad input is one line on stderr, exit code 2 and
// no output; a locate-only run against a CSV baseline writes the three report files.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "icedrill/core/json_io.h"
#include "support/cli.h"
#include "support/tiny_drilling.h"

namespace {

using icedrill::testing::line_count;
using icedrill::testing::run_cli;
using icedrill::testing::temp_dir;

void write(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p) << s;
}

std::string series(double shift_after, int n = 400) {
  std::string s = "time_s,bit_c,phase\n";
  for (int i = 0; i < n; ++i) {
    const double t = 0.5 * i;
    const double v = -115.0 + 0.3 * t + (t >= 100 && t < 150 ? shift_after : 0.0) +
                     0.02 * (((i * 7919) % 11) - 5);
    s += std::to_string(t) + "," + std::to_string(v) + "," + (t < 160 ? "drill" : "dwell") + "\n";
  }
  return s;
}

struct Files {
  std::filesystem::path dir, rec, base, scen, out;
};

Files setup(const std::string& name, const std::string& rec_text, double duration = 250.0) {
  Files f;
  f.dir = temp_dir(name);
  f.rec = f.dir / "rec.csv";
  f.base = f.dir / "base.csv";
  f.scen = f.dir / "scenario.json";
  f.out = f.dir / "diag";
  write(f.rec, rec_text);
  write(f.base, series(0.0));
  write(f.scen,
        R"({"schema_version": 1, "protocol": {"duration_s": )" + std::to_string(duration) + "}}");
  return f;
}

std::string args(const Files& f, const std::string& extra = "") {
  return "diagnose --recording '" + f.rec.string() + "' --scenario '" + f.scen.string() +
         "' --baseline '" + f.base.string() + "' -o '" + f.out.string() + "' " + extra;
}

void expect_bad_input(const Files& f, const std::string& needle, const std::string& extra = "") {
  const auto r = run_cli(args(f, extra));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("icedrill: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.out)) << "output left behind";
}

TEST(DiagnoseCli, LocatesAShiftAndWritesTheReport) {
  const Files f = setup("diag-ok", series(2.0));
  const auto r = run_cli(args(f, "--json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"mismatch_located\""), std::string::npos) << r.out;
  for (const char* file : {"diagnosis.json", "report.md", "figure.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(f.out / file)) << file;
  }
}

TEST(DiagnoseCli, BadRecordingsAreOneLineExitTwo) {
  expect_bad_input(setup("diag-mono", "time_s,bit_c\n0,1\n1,1\n0.5,1\n"), "non-monotonic time");
  expect_bad_input(setup("diag-dup", "time_s,bit_c\n0,1\n1,1\n1,1\n"), "duplicate time");
  expect_bad_input(setup("diag-nan", "time_s,bit_c\n0,1\n1,hot\n2,1\n"), "not a finite number");
  expect_bad_input(setup("diag-unit", "time_s,bit [K]\n0,100\n1,100\n2,100\n"),
                   "not degrees Celsius");
  expect_bad_input(setup("diag-long", series(0.0), 100.0), "longer than the scenario");
  expect_bad_input(setup("diag-sensor", "time_s,thermistor_c\n0,1\n1,1\n2,1\n"),
                   "sensor 'thermistor'");
  expect_bad_input(setup("diag-cand", series(0.0)), "unknown candidate 'warp'",
                   "--candidates convection,warp");
  // A bed-realisation spread needs at least three beds: the scenario's and two others.
  expect_bad_input(setup("diag-real", series(0.0)), "--realisations 1", "--realisations 1");
  expect_bad_input(setup("diag-real-neg", series(0.0)), "--realisations -2", "--realisations -2");
  expect_bad_input(setup("diag-replays", series(0.0)), "--member-replays 6", "--member-replays 6");
  expect_bad_input(setup("diag-step", series(0.0)), "--realisation-step-scale",
                   "--realisation-step-scale 1.5");
  expect_bad_input(setup("diag-lc-factor", series(0.0)), "--local-change-factor",
                   "--local-change-factor -1");
}

// dir/tiny.json (a tiny drilling run, ≈ 100 spheres, 0.02 s, with heat) and dir/rec.csv (a
// 0.02-s recording of its bit, flat with a little ripple).
void write_tiny_case(const std::filesystem::path& dir) {
  const std::string cache = (dir / "cache").string();
  icedrill::core::Json doc = icedrill::testing::tiny_drilling_doc(cache);
  doc["heat"] =
      icedrill::core::Json::parse(R"({"thermal_dt_s": 0.0005, "probe_interval_s": 0.0005})");
  doc["output"] =
      icedrill::core::Json::parse(R"({"series_interval_s": 0.001, "snapshot_interval_s": 0})");
  write(dir / "tiny.json", doc.dump());
  std::string rec = "time_s,bit_c\n";
  for (int i = 1; i <= 40; ++i)
    rec += std::to_string(0.0005 * i) + "," + std::to_string(19.0 - 0.01 * (i % 3)) + "\n";
  write(dir / "rec.csv", rec);
}

// A tiny drilling run (≈ 100 spheres, 0.02 s) diagnosed with a bed-realisation ensemble of two
// other seeds: the runs are stored beside --run and reused, and running them on two workers
// gives the same diagnosis as running them one after the other.
TEST(DiagnoseCli, RealisationsAreStoredReusedAndIndependentOfThreads) {
  const auto dir = temp_dir("diag-real-engine");
  write_tiny_case(dir);
  auto diagnose = [&](const std::string& out, int threads, const std::string& extra = "") {
    const auto r =
        run_cli("diagnose --recording '" + (dir / "rec.csv").string() + "' --scenario '" +
                (dir / "tiny.json").string() + "' --run '" + (dir / "tiny.trace").string() +
                "' --realisations 2 --candidates " + "convection,sensor_lag --threads " +
                std::to_string(threads) + extra + " -o '" + (dir / out).string() + "' --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return icedrill::core::parse_json(r.out);
  };
  const auto first = diagnose("one", 2);
  EXPECT_EQ(first["bed_realisations"]["members"].get<int>(), 3);
  EXPECT_EQ(first["engine"]["realisations"].get<int>(), 2);
  EXPECT_EQ(first["engine"]["realisations_reused"].get<int>(), 0);
  for (const char* f : {"tiny.trace", "tiny.trace.realisation-1", "tiny.trace.realisation-2"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_GT(first["bed_realisations"]["spread_sd_c"]["bit"].get<double>(), 0.0);
  // Every fitted candidate was refitted with its own move to the beds' mean (default 2).
  EXPECT_EQ(first["engine"]["member_replays"].get<int>(), 2);
  for (const auto& c : first["candidates"]) {
    if (c["supported"].get<bool>()) {
      EXPECT_EQ(c["member_replays"].get<int>(), 2) << c["name"];
    }
  }
  // The exact timing and the bed null are the defaults; the bed null's record is there (its
  // ΔBICs empty when the winner does not clear 10).
  EXPECT_TRUE(first["engine"]["bed_null"].get<bool>());
  EXPECT_FALSE(first["engine"]["linear_timing"].get<bool>());
  // The RMSE check against the bed floor is the default: every fitted candidate has one.
  EXPECT_TRUE(first["engine"]["bed_floor_check"].get<bool>());
  for (const auto& c : first["candidates"]) {
    if (c["supported"].get<bool>()) {
      EXPECT_TRUE(c.contains("rmse_bed_floor_c")) << c["name"];
    }
  }
  ASSERT_TRUE(first.contains("bed_null"));
  EXPECT_TRUE(first["bed_null"]["delta_bic"].is_array());
  // The local-change check is on by default (session 21), its limit from the members'
  // pseudo-recordings at factor 1.5; its statistics are reported per sensor.
  EXPECT_TRUE(first["engine"]["local_change_check"].get<bool>());
  EXPECT_EQ(first["engine"]["local_change_null"].get<std::string>(), "pseudo");
  EXPECT_DOUBLE_EQ(first["engine"]["local_change_factor"].get<double>(), 1.5);
  ASSERT_TRUE(first.contains("local_change"));
  EXPECT_FALSE(first["local_change"].empty());
  for (const auto& lc : first["local_change"]) {
    EXPECT_GE(lc["limit_c"].get<double>(), 0.0);
    EXPECT_GT(lc["width_s"].get<double>(), 0.0);
    EXPECT_NEAR(lc["limit_c"].get<double>(), 1.5 * lc["pseudo_max_c"].get<double>(), 1e-15);
  }
  // Stored runs reused (and the comparison switches taken); the traces made on two workers
  // equal those made on one.
  const auto again =
      diagnose("two", 1,
               " --no-bed-null --linear-timing --noise-only-rmse-check --no-local-change-check"
               " --local-change-fixed --local-change-factor 2");
  EXPECT_EQ(again["engine"]["realisations_reused"].get<int>(), 2);
  EXPECT_TRUE(again["engine"]["trace_reused"].get<bool>());
  EXPECT_FALSE(again["engine"]["bed_null"].get<bool>());
  EXPECT_TRUE(again["engine"]["linear_timing"].get<bool>());
  EXPECT_FALSE(again["engine"]["bed_floor_check"].get<bool>());
  EXPECT_FALSE(again["engine"]["local_change_check"].get<bool>());
  EXPECT_EQ(again["engine"]["local_change_null"].get<std::string>(), "fixed");
  EXPECT_DOUBLE_EQ(again["engine"]["local_change_factor"].get<double>(), 2.0);
  for (const auto& c : again["candidates"]) EXPECT_FALSE(c.contains("rmse_bed_floor_c"));
  EXPECT_TRUE(again["bed_null"]["delta_bic"].empty());
  for (const char* f : {"tiny.trace.realisation-1", "tiny.trace.realisation-2"})
    std::filesystem::remove(dir / f);
  const auto serial = diagnose("three", 1);
  EXPECT_EQ(serial["engine"]["realisations_reused"].get<int>(), 0);
  EXPECT_EQ(serial["bed_realisations"], first["bed_realisations"]);
  EXPECT_EQ(serial["baseline"], first["baseline"]);
}

TEST(DiagnoseCli, EverySecondMemberRunsAtTheScaledStep) {
  const auto dir = temp_dir("diag-step-scale");
  write_tiny_case(dir);
  auto diagnose = [&](const std::string& out, const std::string& scale) {
    return run_cli("diagnose --recording '" + (dir / "rec.csv").string() + "' --scenario '" +
                   (dir / "tiny.json").string() + "' --run '" + (dir / "tiny.trace").string() +
                   "' --realisations 2 --candidates convection --member-replays 0 " +
                   "--realisation-step-scale " + scale + " -o '" + (dir / out).string() +
                   "' --json");
  };
  const auto scaled = diagnose("half", "0.5");
  ASSERT_EQ(scaled.exit_code, 0) << scaled.err;
  const auto j = icedrill::core::parse_json(scaled.out);
  EXPECT_EQ(j["engine"]["realisation_step_scale"].get<double>(), 0.5);
  EXPECT_EQ(j["bed_realisations"]["members"].get<int>(), 3);
  // Member 2's stored run has other mechanics than the unscaled member 2 (its timestep), so a
  // diagnosis without the scale refuses it; member 1 and the baseline are the unscaled ones.
  const auto plain = diagnose("plain", "1");
  EXPECT_EQ(plain.exit_code, 2);
  EXPECT_NE(plain.err.find("tiny.trace.realisation-2"), std::string::npos) << plain.err;
  EXPECT_NE(plain.err.find("another scenario's mechanics"), std::string::npos) << plain.err;
  std::filesystem::remove(dir / "tiny.trace.realisation-2");
  const auto remade = diagnose("plain2", "1");
  ASSERT_EQ(remade.exit_code, 0) << remade.err;
  EXPECT_EQ(icedrill::core::parse_json(remade.out)["engine"]["realisations_reused"].get<int>(), 1);
}

TEST(DiagnoseCli, HelpHasExamples) {
  const auto r = run_cli("diagnose --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
}

}  // namespace
