// `icedrill campaign`: a design run through the engine (engine/campaign), resumable, with
// progress on stderr and results.csv ready for `icedrill fit`. docs/campaign.md.
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/engine/campaign/campaign.h"
#include "icedrill/engine/campaign/distributed.h"

namespace icedrill::apps {
namespace {

struct CampaignArgs {
  engine::campaign::CampaignOptions opt;
  int threads = 1;
  bool json = false, quiet = false;
};

void run_campaign_command(CampaignArgs& a) {
  engine::campaign::EngineRunner runner;
  runner.threads = a.threads;
  runner.version = ICEDRILL_VERSION;
  if (!a.quiet) a.opt.log = [](const std::string& line) { std::cerr << line << std::endl; };
  runner.log = a.opt.log;
  // One process, or under mpirun one rank of several (docs/campaign.md): only rank 0 reports.
  const auto sum = engine::campaign::run_campaign_launched(a.opt, runner);
  if (!sum.root) return;
  if (a.json) {
    print_json(sum.to_json());
    return;
  }
  std::cout << "runs      " << sum.runs << " (" << sum.runs_resumed << " resumed"
            << (sum.ranks > 1 ? ", over " + std::to_string(sum.ranks) + " MPI ranks" : "") << ")\n"
            << "lanes     " << sum.lanes << "\n"
            << "rows      " << sum.rows << "\n"
            << "wall time " << sum.wall_time_s << " s\n"
            << "results   " << sum.results_path << "\n";
}

void setup_campaign_command(CLI::App& root) {
  auto a = std::make_shared<CampaignArgs>();
  CLI::App* c = root.add_subcommand(
      "campaign", "run a design through the engine (lanes, resumable); write results.csv");
  c->add_option("--design,-d", a->opt.design_path, "design CSV (icedrill design)")->required();
  c->add_option("--scenario,-s", a->opt.scenario_path, "scenario JSON with heat (docs/scenario.md)")
      ->required();
  c->add_option("--map,-m", a->opt.map_path, "factor -> scenario path bindings (docs/campaign.md)")
      ->required();
  c->add_option("-o,--output", a->opt.out_dir, "output folder (results.csv, run-NNN.h5)")
      ->required();
  c->add_flag("--resume", a->opt.resume, "continue a campaign in the same folder");
  c->add_option("--replicate-seeds", a->opt.replicate_seeds,
                "re-run the centre point on N other bed seeds (pure error from packing)");
  c->add_option("--threads,-t", a->threads, "OpenMP threads per run");
  c->add_flag("--json", a->json, "print a JSON summary on stdout");
  c->add_flag("--quiet,-q", a->quiet, "no progress lines on stderr");
  set_examples(*c,
               "  icedrill design ccd --factors examples/paper/factors.json --alpha rotatable "
               "--center 6 -o design.csv\n"
               "  icedrill campaign --design design.csv --scenario examples/paper/reference.json "
               "--map examples/paper/map.json -o ccd\n"
               "  icedrill campaign -d design.csv -s scenario.json -m map.json -o ccd --resume\n"
               "  mpirun -q -np 4 icedrill campaign -d design.csv -s scenario.json -m map.json "
               "-o ccd\n"
               "  icedrill campaign -d design.csv -s scenario.json -m map.json -o ccd "
               "--replicate-seeds 3\n"
               "  icedrill fit --data ccd/results.csv --factors factors.json "
               "--response sample_c@80s\n\n" +
                   std::string(engine::campaign::built_with_mpi()
                                   ? "MPI: yes (under mpirun -np N the mechanical runs are spread "
                                     "over the ranks; docs/campaign.md)"
                                   : "MPI: no (this build refuses to run as several mpirun "
                                     "ranks; rebuild with Open MPI installed)"));
  c->callback([a] { run_campaign_command(*a); });
}

}  // namespace

ICEDRILL_COMMAND(campaign, 45, setup_campaign_command);

}  // namespace icedrill::apps
