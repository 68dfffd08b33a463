// examples/paper/campaign-state/wall-time.py: a campaign's wall time on the idle machine from
// its stamped progress lines and its HISTORY (docs/validation.md, "Wall time"). Checked on a
// made-up record whose answer is known.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "support/cli.h"

namespace {

using icedrill::testing::run_python;
using icedrill::testing::shell_word;
using icedrill::testing::temp_dir;

class WallTime : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!icedrill::testing::have_python3())
      GTEST_SKIP() << "python3 not installed (scripts/install-deps.sh installs it with the peers)";
    dir_ = temp_dir("wall-time");
  }
  // Runs the script on HISTORY and the stamped log written here; returns its stdout.
  std::string run(const std::string& history, const std::string& stamped) {
    std::ofstream(dir_ / "HISTORY") << history;
    std::ofstream(dir_ / "stamped.log") << stamped;
    std::string args;
    for (const char* f : {"HISTORY", "stamped.log"}) {
      args += shell_word((dir_ / f).string());
      args += ' ';
    }
    const auto r =
        run_python("examples/paper/campaign-state/wall-time.py", args + "2026-01-01T00:00:00Z");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }
  std::filesystem::path dir_;
};

// Six 2-s segments of 10 minutes each on the idle machine; the third and fourth run beside
// CI at nice 19 (30 minutes each), the CI's end falls in the fifth. No HISTORY event lies
// inside the fourth: it must be interpolated all the same. The third, fourth and fifth are
// given the idle pace (10 minutes each): 60 minutes in all, 30 of them measured.
TEST_F(WallTime, APeriodAtNice19IsInterpolatedWhereverItsSegmentsLie) {
  const std::string history =
      "start 2026-01-01T00:00:00Z\n"
      "renice 19 2026-01-01T00:21:00Z (CI)\n"
      "renice 0 2026-01-01T01:21:00Z (CI done)\n";
  const std::string stamped =
      "2026-01-01T00:10:00Z campaign: run-000 at t = 2.0 s of 12 s\n"
      "2026-01-01T00:20:00Z campaign: run-000 at t = 4.0 s of 12 s, ETA 40m\n"
      "2026-01-01T00:50:00Z campaign: run-000 at t = 6.0 s of 12 s, ETA 1h\n"
      "2026-01-01T01:20:00Z campaign: run-000 at t = 8.0 s of 12 s, ETA 1h\n"
      "2026-01-01T01:30:00Z campaign: run-000 at t = 10.0 s of 12 s, ETA 10m\n"
      "2026-01-01T01:40:00Z campaign: run-000 at t = 12.0 s of 12 s\n";
  const std::string out = run(history, stamped);
  EXPECT_NE(out.find("measured segments 0.50 h (6 s of simulated time), idle-machine wall "
                     "time 1.00 h (1.00 h to t = 80 s)"),
            std::string::npos)
      << out;
  // The old rule (an event inside the segment) took the fourth as measured, 30 minutes.
  EXPECT_NE(out.find("   6.0    8.0        30.0       10.0   interpolated"), std::string::npos)
      << out;
}

}  // namespace
