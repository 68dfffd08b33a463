// A campaign killed with SIGKILL at random moments and restarted with --resume ends with a
// results.csv byte-identical to an uninterrupted run's. The campaign runs in a forked child
// (through the library, with the FakeRunner test double, which sleeps in each run so that the
// kills land inside runs, between them and inside the journal writes); the CLI test does the
// same with the real engine.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "campaign_fake_runner.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/json_io.h"
#include "icedrill/core/rng.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace engine = icedrill::engine;
namespace itest = icedrill::testing;

namespace {

const char* kScenario = R"({
  "schema_version": 1,
  "bed": {"bucket_diameter_mm": 16, "depth_mm": 6, "seed": 3,
          "zones": [{"outer_radius_mm": 8, "radius_min_mm": 0.9, "radius_max_mm": 1.1}]},
  "materials": {"soil": {"thermal_conductivity": 50, "specific_heat": 600},
                "drill": {"thermal_conductivity": 27.5, "specific_heat": 600}},
  "drill": {"outer_diameter_mm": 8, "shaft_diameter_mm": 4, "pitch_mm": 4, "length_mm": 20,
            "elements": 4},
  "protocol": {"rpm": 200, "feed_mm_per_min": 1, "phases": [{"type": "drill", "duration_s": 100}]},
  "heat": {"terms": ["contact_conduction"]}
})";

const char* kMap = R"({"schema_version": 1, "bindings": {
  "Kp": "materials.soil.thermal_conductivity", "Cg": "materials.drill.specific_heat",
  "rpm": "protocol.rpm"}})";

// Sixteen mechanical runs (every rpm differs), one lane each; with 2 seed replicates, 18.
std::string design() {
  std::string d = "std_order,run_order,block,point_type,Kp,Cg,rpm\n";
  for (int i = 0; i < 16; ++i) {
    const int n = i + 1;
    d += std::to_string(n) + "," + std::to_string(n) + ",1," + (i == 15 ? "center" : "factorial") +
         "," + (i % 2 ? "90" : "10") + "," + std::to_string(400 + 25 * i) + "," +
         std::to_string(100 + 10 * i) + "\n";
  }
  return d;
}

engine::campaign::CampaignOptions options(const fs::path& dir, const std::string& out) {
  engine::campaign::CampaignOptions o;
  o.scenario_path = (dir / "scenario.json").string();
  o.map_path = (dir / "map.json").string();
  o.design_path = (dir / "design.csv").string();
  o.out_dir = (dir / out).string();
  o.replicate_seeds = 2;  // the seed runs take part in the resume too
  return o;
}

}  // namespace

TEST(CampaignResume, KillNineAtRandomMomentsThenResumeGivesTheSameTable) {
  const fs::path dir = itest::temp_dir("campaign-kill");
  std::ofstream(dir / "scenario.json") << kScenario;
  std::ofstream(dir / "map.json") << kMap;
  std::ofstream(dir / "design.csv") << design();

  // The uninterrupted reference, timed: 18 runs of 30 ms each plus the journal's fsyncs.
  itest::FakeRunner reference_runner;
  reference_runner.sleep_ms = 30;
  const auto t0 = std::chrono::steady_clock::now();
  engine::campaign::run_campaign(options(dir, "uninterrupted"), reference_runner);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(reference_runner.calls, 18);
  const double per_run = wall / 18;
  const std::string expected = itest::slurp(dir / "uninterrupted" / "results.csv");

  // Each attempt waits until its child has journalled one more run for good, then kills it at
  // a moment drawn uniformly in [0, 1] run times later: inside the next run or inside a
  // journal write. Waiting on the journal rather than on the clock keeps every attempt
  // progressing however slow the machine is (a sanitizer build starts far slower than it
  // runs); six attempts finish at least 6 and at most 12 of the 18 runs. Seeded draws.
  const fs::path runs_dir = dir / "killed" / "runs";
  const auto journalled = [&runs_dir] {
    int n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(runs_dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".json") ++n;
    return n;
  };
  core::Rng rng(20261213);
  int kills = 0;
  for (int attempt = 0; attempt < 40 && kills < 6; ++attempt) {
    auto opt = options(dir, "killed");
    opt.resume = true;
    const int before = journalled();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        itest::FakeRunner runner;
        runner.sleep_ms = 30;
        engine::campaign::run_campaign(opt, runner);
      } catch (...) {
        code = 3;
      }
      ::_exit(code);
    }
    int status = 0;
    pid_t reaped = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (journalled() <= before && std::chrono::steady_clock::now() < deadline &&
           (reaped = ::waitpid(pid, &status, WNOHANG)) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (reaped == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(per_run * rng.uniform(0.0, 1.0)));
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    if (WIFSIGNALED(status)) {
      ++kills;
    } else {
      ASSERT_TRUE(WIFEXITED(status));
      ASSERT_EQ(WEXITSTATUS(status), 0) << "the resumed child failed";
      break;  // it finished before the kill: the campaign is complete
    }
  }
  EXPECT_GE(kills, 5);
  // Finish it.
  auto opt = options(dir, "killed");
  opt.resume = true;
  itest::FakeRunner last;
  const auto sum = engine::campaign::run_campaign(opt, last);
  EXPECT_LT(last.calls, 18);  // earlier, killed attempts finished some runs for good
  EXPECT_GT(last.calls, 0);   // and the kills came before the end
  EXPECT_EQ(sum.runs, 18);
  EXPECT_EQ(itest::slurp(dir / "killed" / "results.csv"), expected);
  fs::remove_all(dir);
}

// A journal written before the energy columns existed (its lanes lack frictional_heat_j,
// drive_work_j and torque_omega_work_j) is still a finished run: --resume takes it as it is
// and writes NaN for those columns instead of running the mechanics again.
TEST(CampaignResume, AJournalWithoutTheEnergyColumnsIsNotRunAgain) {
  const fs::path dir = itest::temp_dir("campaign-old-journal");
  std::ofstream(dir / "scenario.json") << kScenario;
  std::ofstream(dir / "map.json") << kMap;
  std::ofstream(dir / "design.csv") << design();
  itest::FakeRunner first;
  engine::campaign::run_campaign(options(dir, "out"), first);
  ASSERT_EQ(first.calls, 18);
  int stripped = 0;
  for (const auto& f : fs::directory_iterator(dir / "out" / "runs")) {
    if (f.path().extension() != ".json") continue;
    core::Json j = core::read_json_file(f.path().string());
    for (auto& lane : j["lanes"])
      for (const char* k : {"frictional_heat_j", "drive_work_j", "torque_omega_work_j"})
        stripped += static_cast<int>(lane.erase(k));
    std::ofstream(f.path()) << j.dump() << "\n";
  }
  ASSERT_EQ(stripped, 3 * 18);
  fs::remove(dir / "out" / "results.csv");
  itest::FakeRunner again;
  auto opt = options(dir, "out");
  opt.resume = true;
  engine::campaign::run_campaign(opt, again);
  EXPECT_EQ(again.calls, 0);
  const auto t = core::read_csv((dir / "out" / "results.csv").string());
  ASSERT_EQ(t.rows.size(), 18u);
  for (const auto& row : t.rows) {
    EXPECT_EQ(row[t.column("frictional_heat_j")], "nan");
    EXPECT_EQ(row[t.column("torque_omega_work_j")], "nan");
  }
  fs::remove_all(dir);
}
