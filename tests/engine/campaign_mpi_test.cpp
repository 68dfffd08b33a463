// The campaign under mpirun: a 2-rank run writes the same results.csv, byte for byte, as a
// one-process run; --resume works across the two; bad input exits 2 with one line and
// writes nothing; a run failing on either rank stops every rank (no hang). The ranks run
// icedrill_campaign_fake (campaign_mpi_fake_main.cpp: the campaign with the FakeRunner test
// double), so each mpirun takes about as long as Open MPI's start-up. Skipped, with the
// reason printed, where this build has no MPI or mpirun is not on PATH.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "campaign_fake_runner.h"
#include "icedrill/core/error.h"
#include "icedrill/core/json_io.h"
#include "icedrill/engine/campaign/distributed.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace campaign = icedrill::engine::campaign;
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
  "rpm": "protocol.rpm"}, "times_s": [20, 80]})";

// Seven mechanical runs (rpm levels), two or three lanes each, plus two seed replicates of the
// centre: nine runs, so the two ranks get five and four.
std::string design() {
  std::string d = "std_order,run_order,block,point_type,Kp,Cg,rpm\n";
  for (int i = 0; i < 20; ++i) {
    const int n = i + 1;
    d += std::to_string(n) + "," + std::to_string(n) + ",1," + (i == 19 ? "center" : "factorial") +
         "," + std::to_string(10 + 7 * (i % 3)) + ".5," + std::to_string(400 + 25 * (i % 2)) + "," +
         std::to_string(100 + 10 * (i % 7)) + "\n";
  }
  return d;
}

struct Shell {
  int exit_code = -1;
  std::string out, err;
};

// Runs a shell command line, capturing its exit code, stdout and stderr.
Shell shell(const std::string& cmd, const fs::path& dir) {
  const fs::path out = dir / "shell.out", err = dir / "shell.err";
  const int status =
      std::system((cmd + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  Shell r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = itest::slurp(out);
  r.err = itest::slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// icedrill_campaign_fake, built beside this test binary (tests/engine/CMakeLists.txt).
fs::path fake_program() {
  return fs::read_symlink("/proc/self/exe").parent_path() / "icedrill_campaign_fake";
}

// Why the MPI tests cannot run here, or empty.
std::string skip_reason() {
  if (!campaign::built_with_mpi()) return "this build has no MPI (CMake did not find it)";
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) return "mpirun is not on PATH";
  if (!fs::exists(fake_program())) return "icedrill_campaign_fake is not built";
  return "";
}

struct MpiCase {
  fs::path dir;
  explicit MpiCase(const std::string& name, const std::string& map = kMap) {
    dir = itest::temp_dir("campaign-mpi-" + name);
    std::ofstream(dir / "scenario.json") << kScenario;
    std::ofstream(dir / "map.json") << map;
    std::ofstream(dir / "design.csv") << design();
  }
  ~MpiCase() { fs::remove_all(dir); }
  campaign::CampaignOptions options(const std::string& out) const {
    campaign::CampaignOptions o;
    o.scenario_path = (dir / "scenario.json").string();
    o.map_path = (dir / "map.json").string();
    o.design_path = (dir / "design.csv").string();
    o.out_dir = (dir / out).string();
    o.replicate_seeds = 2;
    return o;
  }
  // The fake campaign as `ranks` MPI ranks; `timeout 120` so that a hang fails the test
  // (exit 124) instead of stalling the suite. -q: mpirun adds no banner of its own.
  std::string command(int ranks, const std::string& out, const std::string& extra) const {
    const auto o = options(out);
    return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 120 mpirun -q "
           "--oversubscribe -np " +
           std::to_string(ranks) + " '" + fake_program().string() + "' '" + o.design_path + "' '" +
           o.scenario_path + "' '" + o.map_path + "' '" + o.out_dir + "' --replicate-seeds 2 " +
           extra;
  }
  Shell mpirun(int ranks, const std::string& out, const std::string& extra = "") const {
    return shell(command(ranks, out, extra), dir);
  }
  std::string serial_results() const {
    itest::FakeRunner runner;
    campaign::run_campaign(options("serial"), runner);
    EXPECT_EQ(runner.calls, 9);
    return itest::slurp(dir / "serial" / "results.csv");
  }
};

int journalled(const fs::path& out) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "runs", ec))
    n += e.path().extension() == ".json";
  return n;
}

int count(const std::string& s, const std::string& needle) {
  int n = 0;
  for (auto p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}

#define SKIP_WITHOUT_MPI()                                         \
  do {                                                             \
    const std::string why = skip_reason();                         \
    if (!why.empty()) GTEST_SKIP() << "MPI test skipped: " << why; \
  } while (0)

}  // namespace

TEST(CampaignMpi, LaunchInfoComesFromTheLaunchersEnvironment) {
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ::unsetenv("OMPI_COMM_WORLD_RANK");
  ::unsetenv("PMI_SIZE");
  ::unsetenv("PMI_RANK");
  auto li = campaign::launch_info_from_env();
  EXPECT_EQ(li.size, 1);
  EXPECT_EQ(li.rank, 0);
  ::setenv("OMPI_COMM_WORLD_SIZE", "4", 1);
  ::setenv("OMPI_COMM_WORLD_RANK", "3", 1);
  li = campaign::launch_info_from_env();
  EXPECT_EQ(li.size, 4);
  EXPECT_EQ(li.rank, 3);
  ::setenv("OMPI_COMM_WORLD_RANK", "4", 1);  // inconsistent: not a launch
  EXPECT_EQ(campaign::launch_info_from_env().size, 1);
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ::unsetenv("OMPI_COMM_WORLD_RANK");
  ::setenv("PMI_SIZE", "2", 1);
  ::setenv("PMI_RANK", "1", 1);
  li = campaign::launch_info_from_env();
  EXPECT_EQ(li.size, 2);
  EXPECT_EQ(li.rank, 1);
  ::unsetenv("PMI_SIZE");
  ::unsetenv("PMI_RANK");
}

TEST(CampaignMpi, SeveralRanksWithoutMpiAreRefused) {
  // A build without MPI started by mpirun would run N whole campaigns into one folder.
  try {
    campaign::check_launch({0, 2}, false);
    FAIL() << "expected an InputError";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("built without MPI"), std::string::npos) << e.what();
    EXPECT_EQ(e.exit_code(), 2);
  }
  EXPECT_NO_THROW(campaign::check_launch({0, 1}, false));
  EXPECT_NO_THROW(campaign::check_launch({0, 2}, true));
}

TEST(CampaignMpi, TwoRanksWriteTheSameResultsAsOneProcess) {
  SKIP_WITHOUT_MPI();
  MpiCase c("equal");
  const std::string expected = c.serial_results();
  const Shell r = c.mpirun(2, "mpi");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(itest::slurp(c.dir / "mpi" / "results.csv"), expected);
  const auto sum = core::parse_json(r.out);  // one summary: only rank 0 prints
  EXPECT_EQ(sum["ranks"].get<int>(), 2);
  EXPECT_EQ(sum["runs"].get<int>(), 9);
  EXPECT_EQ(sum["runs_resumed"].get<int>(), 0);
  // Both ranks ran runs (round-robin: 5 and 4); progress came once per run, from rank 0.
  EXPECT_EQ(count(r.err, "runs done"), 9) << r.err;
  EXPECT_EQ(count(r.err, "on rank 0:"), 5) << r.err;
  EXPECT_EQ(count(r.err, "on rank 1:"), 4) << r.err;
  EXPECT_EQ(count(r.err, "rows written"), 1) << r.err;
  // Every run is journalled and has its run file, as in a one-process campaign.
  for (int g = 0; g < 9; ++g) {
    char name[32];
    std::snprintf(name, sizeof name, "run-%03d", g);
    EXPECT_TRUE(fs::exists(c.dir / "mpi" / "runs" / (std::string(name) + ".json"))) << name;
    EXPECT_TRUE(fs::exists(c.dir / "mpi" / (std::string(name) + ".h5"))) << name;
  }
}

TEST(CampaignMpi, ResumeWorksBetweenOneProcessAndTwoRanks) {
  SKIP_WITHOUT_MPI();
  MpiCase c("resume");
  const std::string expected = c.serial_results();
  // A folder with runs 0, 3, 4 and 8 journalled (as a killed campaign leaves it): the two
  // ranks redo only the other five.
  fs::copy(c.dir / "serial", c.dir / "partial", fs::copy_options::recursive);
  fs::remove(c.dir / "partial" / "results.csv");
  for (const char* g : {"001", "002", "005", "006", "007"})
    fs::remove(c.dir / "partial" / "runs" / ("run-" + std::string(g) + ".json"));
  const Shell r = c.mpirun(2, "partial", "--resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(core::parse_json(r.out)["runs_resumed"].get<int>(), 4);
  EXPECT_EQ(count(r.err, "runs done"), 5) << r.err;
  EXPECT_EQ(itest::slurp(c.dir / "partial" / "results.csv"), expected);
  // Without --resume the finished folder is refused, on every rank, with one line.
  const Shell again = c.mpirun(2, "partial");
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_EQ(itest::line_count(again.err), 1) << again.err;
}

TEST(CampaignMpi, BadInputExitsTwoWithOneLineAndWritesNothing) {
  SKIP_WITHOUT_MPI();
  MpiCase c("bad", R"({"schema_version": 1, "bindings": {"Kp": "materials.soil.conductivity"}})");
  const Shell r = c.mpirun(2, "out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(itest::line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("materials.soil.conductivity"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(c.dir / "out"));
}

// Run `run` fails on rank `rank`: exit 1 with one line (not a hang: timeout would give 124),
// no results.csv, fewer than all runs journalled, and --resume then finishes the same table.
void failing_run_stops_every_rank(int run, int rank) {
  MpiCase c("fail-" + std::to_string(run));
  const std::string expected = c.serial_results();
  // 50 ms per run: the other rank is inside a run when the failure comes, finishes it, and
  // starts no more.
  const Shell r = c.mpirun(2, "out", "--quiet --sleep-ms 50 --fail-run " + std::to_string(run));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(itest::line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("injected failure"), std::string::npos) << r.err;
  if (rank != 0) {
    EXPECT_NE(r.err.find("MPI rank " + std::to_string(rank) + " of 2"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(c.dir / "out" / "results.csv"));
  EXPECT_LT(journalled(c.dir / "out"), 9);
  const Shell resumed = c.mpirun(2, "out", "--quiet --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(itest::slurp(c.dir / "out" / "results.csv"), expected);
}

// Round-robin: run 1 is rank 1's first, run 2 rank 0's second.
TEST(CampaignMpi, AFailingRunOnRankOneStopsEveryRank) {
  SKIP_WITHOUT_MPI();
  failing_run_stops_every_rank(1, 1);
}

TEST(CampaignMpi, AFailingRunOnRankZeroStopsEveryRank) {
  SKIP_WITHOUT_MPI();
  failing_run_stops_every_rank(2, 0);
}

// Children of a process (from /proc), and whether a process is gone (or a zombie: dead).
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> kids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    const auto close = stat.rfind(')');  // "pid (comm) state ppid ..."
    if (close == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %d", &state, &ppid) == 2 && ppid == parent)
      kids.push_back(pid_t(std::stoi(name)));
  }
  return kids;
}

bool gone(pid_t p) {
  std::ifstream in("/proc/" + std::to_string(p) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return true;
  const auto close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] == 'Z';
}

TEST(CampaignMpi, KillNineOfTheWholeJobThenResumeGivesTheSameTable) {
  SKIP_WITHOUT_MPI();
  MpiCase c("kill");
  const std::string expected = c.serial_results();
  // mpirun and its two ranks, killed with SIGKILL as soon as two runs are journalled: 300 ms
  // per run, so at least two rounds of runs are still to come, and the kill lands inside runs
  // or journal writes. (Open MPI puts each rank in a process group of its own, so the ranks
  // are found as mpirun's children and killed by their ids, each one we started.)
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd =
        "exec " + c.command(2, "killed", "--quiet --sleep-ms 300") + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto waited = [&] { return std::chrono::steady_clock::now() - t0; };
  int status = 0;
  while (journalled(c.dir / "killed") < 2 && waited() < std::chrono::seconds(60)) {
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the job ended before the kill";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // sh execs env, env execs timeout; timeout forks mpirun, mpirun the ranks.
  std::vector<pid_t> job{pid};
  for (std::size_t i = 0; i < job.size(); ++i)
    for (pid_t k : children_of(job[i])) job.push_back(k);
  EXPECT_GE(job.size(), 4u) << "timeout, mpirun and two ranks";
  for (pid_t p : job) ::kill(p, SIGKILL);
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  for (pid_t p : job)
    while (!gone(p) && waited() < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (pid_t p : job) EXPECT_TRUE(gone(p)) << p;
  EXPECT_FALSE(fs::exists(c.dir / "killed" / "results.csv"));
  const int kept = journalled(c.dir / "killed");
  EXPECT_GE(kept, 2);
  EXPECT_LT(kept, 9);
  const Shell r = c.mpirun(2, "killed", "--resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(core::parse_json(r.out)["runs_resumed"].get<int>(), kept);
  EXPECT_EQ(itest::slurp(c.dir / "killed" / "results.csv"), expected);
}
