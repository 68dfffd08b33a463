// `mpirun -np 2 icedrill campaign` with the real engine on the tiny scenario of
// campaign_cli_test.cpp (≈ 100 spheres, 0.02 s of drilling, three mechanical runs): the same
// results.csv, byte for byte, as one process; and bad input under mpirun is exit 2 with one
// line and nothing written. (The ranks load the bed the one-process run settled and cached,
// which keeps the test short; that a cached bed gives the same numbers as a fresh one is
// what the campaign's kill -9 / --resume test already relies on.)
// Skipped, with the reason printed, where mpirun is missing or the build has no MPI.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "campaign_cli_inputs.h"
#include "icedrill/core/json_io.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace itest = icedrill::testing;
using icedrill::testing::run_cli;

namespace {

// Rank 0 gets runs 0 and 2, rank 1 run 1 (three mechanical runs on one bed).
using icedrill::testing::campaign_tiny_scenario;
const char* const kMap = icedrill::testing::kCampaignMap;
const char* const kDesign = icedrill::testing::kCampaignDesign;

std::string skip_reason() {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) return "mpirun is not on PATH";
  // `icedrill campaign --help` names mpirun only in a build with MPI.
  const auto help = run_cli("campaign --help");
  if (help.out.find("MPI: yes") == std::string::npos) return "this icedrill was built without MPI";
  return "";
}

struct Shell {
  int exit_code = -1;
  std::string out, err;
};

Shell shell(const std::string& cmd, const fs::path& dir) {
  const fs::path out = dir / "shell.out", err = dir / "shell.err";
  const int status =
      std::system((cmd + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  Shell r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = itest::slurp(out);
  r.err = itest::slurp(err);
  return r;
}

struct Case {
  fs::path dir;
  explicit Case(const std::string& name, const std::string& map = kMap) {
    dir = itest::temp_dir("campaign-mpi-cli-" + name);
    std::ofstream(dir / "scenario.json") << campaign_tiny_scenario(dir / "cache").dump(2);
    std::ofstream(dir / "map.json") << map;
    std::ofstream(dir / "design.csv") << kDesign;
  }
  ~Case() { fs::remove_all(dir); }
  std::string args(const std::string& scenario, const std::string& out) const {
    return "campaign --design '" + (dir / "design.csv").string() + "' --scenario '" +
           (dir / scenario).string() + "' --map '" + (dir / "map.json").string() + "' -o '" +
           (dir / out).string() + "' ";
  }
  Shell mpirun(const std::string& args) const {
    return shell(
        std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 300 "
                    "mpirun -q --oversubscribe -np 2 '") +
            ICEDRILL_BIN + "' " + args,
        dir);
  }
};

}  // namespace

TEST(CampaignMpiCli, TwoRanksWithTheEngineWriteTheSameResultsAsOneProcess) {
  const std::string why = skip_reason();
  if (!why.empty()) GTEST_SKIP() << "MPI test skipped: " << why;
  Case c("equal");
  const auto serial = run_cli(c.args("scenario.json", "serial") + "-q");
  ASSERT_EQ(serial.exit_code, 0) << serial.err;
  const Shell r = c.mpirun(c.args("scenario.json", "mpi") + "--json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sum = core::parse_json(r.out);
  EXPECT_EQ(sum["ranks"].get<int>(), 2);
  EXPECT_EQ(sum["runs"].get<int>(), 3);
  EXPECT_NE(r.err.find("on rank 1:"), std::string::npos) << r.err;
  const std::string expected = itest::slurp(c.dir / "serial" / "results.csv");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(itest::slurp(c.dir / "mpi" / "results.csv"), expected);
  for (const char* f : {"run-000.h5", "run-001.h5", "run-002.h5"})
    EXPECT_TRUE(fs::exists(c.dir / "mpi" / f)) << f;
}

TEST(CampaignMpiCli, BadInputUnderMpirunIsExit2WithOneLine) {
  const std::string why = skip_reason();
  if (!why.empty()) GTEST_SKIP() << "MPI test skipped: " << why;
  std::string map = kMap;
  map.replace(map.find("protocol.rpm"), 12, "protocol.rmp");
  Case c("bad", map);
  const Shell r = c.mpirun(c.args("scenario.json", "out"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(itest::line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("icedrill: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("protocol.rmp"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(c.dir / "out"));
}
