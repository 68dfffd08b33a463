// TEST PROGRAM, not a simulator: `icedrill campaign`'s distribution (run_campaign_launched) with
// the FakeRunner test double instead of the DEM engine, so that campaign_mpi_test.cpp can start
// it under mpirun and compare its results.csv with a one-process run in well under a second.
//   icedrill_campaign_fake DESIGN SCENARIO MAP OUT [--resume] [--replicate-seeds N]
//                          [--sleep-ms MS] [--fail-run G] [--quiet]
// --fail-run G: the run with id G throws (an engine failure on whichever rank runs it).
// Exit codes and the one error line as in apps/src/main.cpp.
#include <cstdlib>
#include <iostream>
#include <string>

#include "campaign_fake_runner.h"
#include "icedrill/core/error.h"
#include "icedrill/engine/campaign/distributed.h"

namespace {

class FailingRunner : public icedrill::testing::FakeRunner {
 public:
  int fail_run = -1;
  icedrill::engine::campaign::GroupResult run(
      const icedrill::engine::campaign::GroupSpec& spec) override {
    if (spec.id == fail_run)
      throw icedrill::core::InternalError("run-" + std::to_string(spec.id) +
                                          ": injected failure (test double)");
    return FakeRunner::run(spec);
  }
};

}  // namespace

int main(int argc, char** argv) {
  namespace campaign = icedrill::engine::campaign;
  if (argc < 5) {
    std::cerr << "usage: icedrill_campaign_fake DESIGN SCENARIO MAP OUT [options]\n";
    return 2;
  }
  campaign::CampaignOptions opt;
  opt.design_path = argv[1];
  opt.scenario_path = argv[2];
  opt.map_path = argv[3];
  opt.out_dir = argv[4];
  FailingRunner runner;
  bool quiet = false;
  for (int i = 5; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
    if (a == "--resume")
      opt.resume = true;
    else if (a == "--replicate-seeds")
      opt.replicate_seeds = next();
    else if (a == "--sleep-ms")
      runner.sleep_ms = next();
    else if (a == "--fail-run")
      runner.fail_run = next();
    else if (a == "--quiet")
      quiet = true;
  }
  if (!quiet) opt.log = [](const std::string& line) { std::cerr << line << std::endl; };
  try {
    const auto sum = campaign::run_campaign_launched(opt, runner);
    if (sum.root) std::cout << sum.to_json().dump() << "\n";
  } catch (const icedrill::core::Error& e) {
    std::cerr << "icedrill: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "icedrill: error: internal failure: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
