// `icedrill campaign` end to end with the real engine on a tiny scenario (≈ 100 spheres,
// 0.02 s of drilling): lanes and runs, results.csv, one HDF5 per run, progress on stderr,
// kill -9 + --resume, and the bad-input contract (exit 2, one line, nothing overwritten).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "campaign_cli_inputs.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/json_io.h"
#include "icedrill/core/rng.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace itest = icedrill::testing;
using icedrill::testing::run_cli;

namespace {

using icedrill::testing::campaign_tiny_scenario;
const char* const kMap = icedrill::testing::kCampaignMap;
const char* const kDesign = icedrill::testing::kCampaignDesign;

struct Case {
  fs::path dir;
  Case(const std::string& name, const std::string& design = kDesign,
       const std::string& map = kMap) {
    dir = itest::temp_dir("campaign-cli-" + name);
    std::ofstream(dir / "scenario.json") << campaign_tiny_scenario(dir / "cache").dump(2);
    std::ofstream(dir / "map.json") << map;
    std::ofstream(dir / "design.csv") << design;
  }
  ~Case() { fs::remove_all(dir); }
  // `icedrill campaign ... -o DIR/out --resume` as a child process, output discarded.
  pid_t spawn(const std::string& out) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string d = dir.string();
      ::execl(ICEDRILL_BIN, ICEDRILL_BIN, "campaign", "--design", (d + "/design.csv").c_str(),
              "--scenario", (d + "/scenario.json").c_str(), "--map", (d + "/map.json").c_str(),
              "-o", (d + "/" + out).c_str(), "--resume", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }
  std::string args(const std::string& out, const std::string& extra = "") const {
    return "campaign --design '" + (dir / "design.csv").string() + "' --scenario '" +
           (dir / "scenario.json").string() + "' --map '" + (dir / "map.json").string() + "' -o '" +
           (dir / out).string() + "' " + extra;
  }
};

void expect_bad_input(const itest::CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(itest::line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

}  // namespace

TEST(CampaignCli, RunsTheDesignAsLanesOfMechanicalRuns) {
  Case c("run");
  const auto r = run_cli(c.args("out", "--json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sum = core::parse_json(r.out);
  EXPECT_EQ(sum["runs"].get<int>(), 3);  // rpm 200, 400, 300
  EXPECT_EQ(sum["lanes"].get<int>(), 5);
  EXPECT_NE(r.err.find("runs done"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;
  for (const char* f : {"run-000.h5", "run-001.h5", "run-002.h5", "results.csv", "campaign.json"})
    EXPECT_TRUE(fs::exists(c.dir / "out" / f)) << f;
  const auto t = core::read_csv((c.dir / "out" / "results.csv").string());
  ASSERT_EQ(t.rows.size(), 5u);
  for (const char* col :
       {"bit_c@0.01s", "bit_c@0.02s", "sample_c@0.02s", "sample_peak_c", "ice_lost_kg",
        "mean_torque_nm", "frictional_heat_j", "drive_work_j", "torque_omega_work_j"})
    ASSERT_TRUE(t.find_column(col)) << col;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    // The drill starts at 20 °C and the bed at -180 °C: the bit reading lies between them.
    const double bit = t.number(i, t.column("bit_c@0.02s"));
    EXPECT_GT(bit, -180.0);
    EXPECT_LE(bit, 20.0 + 1e-9);
    EXPECT_TRUE(std::isfinite(t.number(i, t.column("mean_torque_nm"))));
    // The energies of the run: friction at the drill heats, the drill works on the bed, and
    // the torque's share of that work is positive and not more than the whole.
    const double friction = t.number(i, t.column("frictional_heat_j"));
    const double work = t.number(i, t.column("drive_work_j"));
    const double torque_work = t.number(i, t.column("torque_omega_work_j"));
    EXPECT_GT(friction, 0.0);
    EXPECT_GT(torque_work, 0.0);
    EXPECT_LE(torque_work, work * (1.0 + 1e-12));
  }
  // The drill's work belongs to the mechanics: the same in both lanes of run 0.
  EXPECT_EQ(t.rows[0][t.column("drive_work_j")], t.rows[1][t.column("drive_work_j")]);
  // Same mechanics, different thermal settings: same torque, different bit temperature.
  EXPECT_EQ(t.rows[0][t.column("mean_torque_nm")], t.rows[1][t.column("mean_torque_nm")]);
  EXPECT_NE(t.rows[0][t.column("bit_c@0.02s")], t.rows[1][t.column("bit_c@0.02s")]);
  EXPECT_EQ(t.rows[0][t.column("mechanical_run")], t.rows[1][t.column("mechanical_run")]);
  EXPECT_NE(t.rows[0][t.column("mechanical_run")], t.rows[2][t.column("mechanical_run")]);
}

TEST(CampaignCli, KillNineAndResumeGivesTheSameResults) {
  // Eight mechanical runs (eight rpm levels), one lane each.
  std::string design = "std_order,run_order,block,point_type,Kp,Cg,rpm\n";
  for (int i = 0; i < 8; ++i)
    design += std::to_string(i + 1) + "," + std::to_string(i + 1) + ",1,factorial," +
              (i % 2 ? "150" : "50") + ",5," + std::to_string(200 + 25 * i) + "\n";
  Case c("kill", design);
  const auto full = run_cli(c.args("full", "-q"));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const std::string expected = itest::slurp(c.dir / "full" / "results.csv");
  // One run's wall time (the median of the journal's; the first also settled the bed, which is
  // cached from then on). Each attempt is killed at 0.4-1.2 run times after its start, so six
  // attempts do at most 7.2 of the 8 runs: every kill lands inside the campaign.
  std::vector<double> walls;
  for (int g = 0; g < 8; ++g) {
    char name[32];
    std::snprintf(name, sizeof name, "run-%03d.json", g);
    walls.push_back(core::read_json_file((c.dir / "full" / "runs" / name).string())["wall_time_s"]
                        .get<double>());
  }
  std::sort(walls.begin(), walls.end());
  const double per_run = walls[4];
  core::Rng rng(7);
  int kills = 0;
  for (int attempt = 0; attempt < 30 && kills < 6; ++attempt) {
    const pid_t pid = c.spawn("killed");
    ASSERT_GE(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(per_run * rng.uniform(0.4, 1.2)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) {
      ++kills;
    } else {
      ASSERT_EQ(WEXITSTATUS(status), 0);
      break;
    }
  }
  EXPECT_GE(kills, 5);
  const auto last = run_cli(c.args("killed", "--resume -q"));
  ASSERT_EQ(last.exit_code, 0) << last.err;
  EXPECT_EQ(itest::slurp(c.dir / "killed" / "results.csv"), expected);
}

// A run writes checkpoints (output.checkpoint_interval_s, here every 0.002 s of the 0.02 s);
// killed after one, the resumed campaign continues the run from it (and says so) and writes
// the same results.csv as the campaign that went through; the checkpoint is gone afterwards.
TEST(CampaignCli, KilledRunContinuesFromItsCheckpoint) {
  Case c("ckpt",
         "std_order,run_order,block,point_type,Kp,Cg,rpm\n"
         "1,1,1,factorial,50,3,200\n2,2,1,factorial,150,8,200\n");
  core::Json sc = campaign_tiny_scenario(c.dir / "cache");
  sc["output"]["checkpoint_interval_s"] = 0.002;
  std::ofstream(c.dir / "scenario.json") << sc.dump(2);
  const auto full = run_cli(c.args("full", "-q"));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const std::string expected = itest::slurp(c.dir / "full" / "results.csv");
  EXPECT_FALSE(fs::exists(c.dir / "full" / "run-000.h5.checkpoint"));
  const fs::path ckpt = c.dir / "killed" / "run-000.h5.checkpoint";
  core::Rng rng(11);
  bool caught = false;
  for (int attempt = 0; attempt < 20 && !caught; ++attempt) {
    fs::remove_all(c.dir / "killed");
    const pid_t pid = c.spawn("killed");
    ASSERT_GE(pid, 0);
    int status = 0;
    bool exited = false;
    while (!fs::exists(ckpt) && !exited) {
      exited = ::waitpid(pid, &status, WNOHANG) == pid;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (exited) continue;  // finished before a checkpoint was seen: try again
    std::this_thread::sleep_for(std::chrono::microseconds(int(rng.uniform(0, 20000))));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    caught = WIFSIGNALED(status) && fs::exists(ckpt) &&
             !fs::exists(c.dir / "killed" / "runs" / "run-000.json");
  }
  ASSERT_TRUE(caught) << "no attempt was killed between a checkpoint and the end of the run";
  auto stale_files = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(c.dir / "killed"))
      n += e.path().filename().string().rfind("run-000.h5.tmp.", 0) == 0;
    return n;
  };
  EXPECT_GE(stale_files(), 1);  // the killed attempt's half-written run file
  const auto last = run_cli(c.args("killed", "--resume"));
  ASSERT_EQ(last.exit_code, 0) << last.err;
  EXPECT_NE(last.err.find("run-000 continues from run-000.h5.checkpoint"), std::string::npos)
      << last.err;
  // Progress inside the run: one line per checkpoint, with an ETA from the second on.
  EXPECT_NE(last.err.find("campaign: run-000 at t = "), std::string::npos) << last.err;
  EXPECT_NE(last.err.find(" s of 0.02 s, ETA "), std::string::npos) << last.err;
  EXPECT_EQ(itest::slurp(c.dir / "killed" / "results.csv"), expected);
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_EQ(stale_files(), 0);  // removed by the resumed run
}

// A checkpoint the run cannot continue from (here not a checkpoint at all; in practice one
// written over another settled bed, docs/run-file.md) is set aside: the run starts again
// from t = 0, says so on stderr, and the results are those of the campaign that went through.
TEST(CampaignCli, ACheckpointTheRunCannotContinueFromIsRunAgainAndSaysSo) {
  Case c("badckpt",
         "std_order,run_order,block,point_type,Kp,Cg,rpm\n"
         "1,1,1,factorial,50,3,200\n2,2,1,factorial,150,8,200\n");
  const auto full = run_cli(c.args("out", "-q"));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const std::string expected = itest::slurp(c.dir / "out" / "results.csv");
  // The run unfinished again (no journal entry, no table), with a useless checkpoint.
  fs::remove(c.dir / "out" / "runs" / "run-000.json");
  fs::remove(c.dir / "out" / "results.csv");
  std::ofstream(c.dir / "out" / "run-000.h5.checkpoint") << "not a checkpoint\n";
  const auto again = run_cli(c.args("out", "--resume"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("campaign: run-000 cannot continue from run-000.h5.checkpoint ("),
            std::string::npos)
      << again.err;
  EXPECT_NE(again.err.find("it starts again from t = 0"), std::string::npos) << again.err;
  EXPECT_EQ(itest::slurp(c.dir / "out" / "results.csv"), expected);
  EXPECT_FALSE(fs::exists(c.dir / "out" / "run-000.h5.checkpoint"));
}

TEST(CampaignCli, UnknownScenarioParameterIsExit2) {
  std::string map = kMap;
  map.replace(map.find("protocol.rpm"), 12, "protocol.rmp");
  Case c("unknown", kDesign, map);
  expect_bad_input(run_cli(c.args("out")), "protocol.rmp");
  EXPECT_FALSE(fs::exists(c.dir / "out"));
}

TEST(CampaignCli, DesignMissingAMappedFactorIsExit2) {
  std::string d = kDesign;
  d.replace(d.find(",Cg,"), 4, ",Cx,");
  Case c("missing", d);
  expect_bad_input(run_cli(c.args("out")), "'Cg'");
  EXPECT_FALSE(fs::exists(c.dir / "out"));
}

TEST(CampaignCli, NegativeConductivityIsExit2) {
  std::string d = kDesign;
  d.replace(d.find("4,4,1,factorial,150,"), 20, "4,4,1,factorial,-15,");
  Case c("negative", d);
  expect_bad_input(run_cli(c.args("out")), "thermal_conductivity = -15");
  EXPECT_FALSE(fs::exists(c.dir / "out"));
}

TEST(CampaignCli, ResumeOnAFolderFromAnotherScenarioIsExit2) {
  Case c("other");
  ASSERT_EQ(run_cli(c.args("out", "-q")).exit_code, 0);
  const std::string before = itest::slurp(c.dir / "out" / "results.csv");
  auto sc = core::read_json_file((c.dir / "scenario.json").string());
  sc["materials"]["soil"]["initial_temperature_c"] = -170;
  std::ofstream(c.dir / "scenario.json") << sc.dump(2);
  expect_bad_input(run_cli(c.args("out", "--resume")), "another scenario");
  EXPECT_EQ(itest::slurp(c.dir / "out" / "results.csv"), before);
}
