// `icedrill simulate`: run one DEM drilling scenario and write run.h5 (+ .xdmf).
#include <cstdio>
#include <iostream>
#include <memory>
#include <numeric>

#include <CLI/CLI.hpp>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/progress.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/heat/heat_model.h"
#include "icedrill/engine/liggghts_export.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"

namespace icedrill::apps {
namespace {

// Particle-steps per second per thread assumed by --dry-run's estimate; measured on this
// project's machine for drilling (bench/README.md, "DEM engine").
constexpr double kEstimatedRatePerThread = 5.5e6;

struct SimulateArgs {
  std::string scenario, output, restart, export_dir, series_csv;
  int threads = 1;
  bool dry_run = false, json = false, no_cache = false, thaw = false;
  double stop_time = -1.0, checkpoint_at = -1.0;
};

void run(const SimulateArgs& a) {
  engine::Scenario sc = engine::read_scenario(a.scenario);
  if (a.no_cache) sc.bed.cache = false;
  if (a.threads < 1)
    throw core::InputError("--threads " + std::to_string(a.threads) + " is below 1", "command line",
                           "give 1 or more threads");
  const double t_end = a.stop_time >= 0 ? std::min(a.stop_time, sc.duration()) : sc.duration();
  const double dt = sc.dt();
  const auto steps = static_cast<long long>(std::llround(t_end / dt));
  if (!a.export_dir.empty()) {
    const auto e = engine::export_liggghts(sc, a.export_dir, a.threads);
    if (a.json)
      print_json({{"particles", e.particles}, {"bed_top_m", e.bed_top}, {"dir", a.export_dir}});
    else
      std::printf("wrote %s/{bed.data,auger.stl,case.vars}: %zu particles\n", a.export_dir.c_str(),
                  e.particles);
    return;
  }
  if (a.dry_run) {
    engine::validate_heat(sc.doc, sc.source);  // the whole scenario, heat included
    const auto zc = engine::zone_counts(sc);
    const long long n = std::accumulate(zc.begin(), zc.end(), 0LL);
    const double est =
        static_cast<double>(n) * static_cast<double>(steps) / (kEstimatedRatePerThread * a.threads);
    core::Json j = {
        {"particles", n},      {"timestep_s", dt},          {"rayleigh_time_s", sc.rayleigh_dt()},
        {"steps", steps},      {"simulated_time_s", t_end}, {"estimated_wall_time_s", est},
        {"threads", a.threads}};
    if (a.json) {
      print_json(j);
    } else {
      std::printf("particles      %lld\n", n);
      std::printf("timestep       %.4g s (%.3g x Rayleigh time %.4g s)\n", dt,
                  dt / sc.rayleigh_dt(), sc.rayleigh_dt());
      std::printf("steps          %lld (%.4g s simulated)\n", steps, t_end);
      std::printf(
          "estimated wall %s on %d thread(s) (at %.3g particle-steps/s per thread, "
          "bed settling not included)\n",
          core::format_duration(est).c_str(), a.threads, kEstimatedRatePerThread);
    }
    return;
  }
  if (a.output.empty())
    throw core::InputError("no output file given", "command line",
                           "add -o run.h5 (or --dry-run to only plan the run)");
  // Every file the run writes is checked before it starts, not found unwritable at its end.
  core::check_output_file(a.output);
  if (!a.series_csv.empty()) core::check_output_file(a.series_csv);
  engine::RunOptions opt;
  opt.threads = a.threads;
  opt.progress = !a.json;
  opt.output = a.output;
  opt.version = ICEDRILL_VERSION;
  opt.restart = a.restart;
  if (a.thaw && a.restart.empty())
    throw core::InputError("--thaw needs --restart", "command line",
                           "give the checkpoint whose frozen far field should thaw");
  opt.thaw = a.thaw;
  opt.stop_time = a.stop_time;
  opt.series_csv = a.series_csv;
  opt.checkpoint_at = a.checkpoint_at;
  const engine::RunSummary s = engine::run_simulation(sc, opt);
  if (a.json) {
    core::Json j = s.to_json();
    j["output"] = a.output;
    print_json(j);
  } else {
    std::printf("particles          %zu%s\n", s.particles,
                s.bed_from_cache ? " (bed from cache)" : "");
    std::printf("steps              %lld of %.4g s\n", static_cast<long long>(s.steps), s.dt);
    std::printf("simulated          %.4g s, bit depth %.2f mm\n", s.simulated_time,
                s.final_depth * 1e3);
    std::printf("drill              torque %.4g N*m, force %.4g N (last 10 %%), work %.4g J\n",
                s.mean_torque, s.mean_force, s.work);
    std::printf("wall time          %s (%.3g particle-steps/s)\n",
                core::format_duration(s.wall_time).c_str(),
                s.loop_time > 0 ? static_cast<double>(s.particles) * s.steps / s.loop_time : 0.0);
    std::printf("output             %s\n", a.output.c_str());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* c = root.add_subcommand("simulate", "run one DEM drilling scenario, write run.h5");
  c->add_option("--scenario,-s", args->scenario, "scenario JSON (docs/scenario.md)")->required();
  c->add_option("-o,--output", args->output, "run file to write (HDF5, docs/run-file.md)");
  c->add_option("--threads,-t", args->threads, "OpenMP threads (same count, same bits)");
  c->add_flag("--dry-run", args->dry_run,
              "check the whole scenario (heat included) and print particles, timestep, steps and "
              "estimated time");
  c->add_flag("--json", args->json, "print a JSON summary on stdout");
  c->add_option("--series-csv", args->series_csv,
                "also write the time series (depth, force, torque, ...) as CSV to this file");
  c->add_option("--restart", args->restart, "continue from a checkpoint of the same scenario");
  c->add_flag("--thaw", args->thaw,
              "with --restart: thaw the checkpoint's frozen far field and freeze nothing after "
              "(the run beside a plain restart measures what the freeze changes)");
  c->add_option("--stop-time", args->stop_time, "end early at this simulated time [s]");
  c->add_option("--checkpoint-at", args->checkpoint_at,
                "write <output>.checkpoint when this simulated time is reached [s]");
  c->add_option("--export-liggghts", args->export_dir,
                "write the settled bed, drill and constants for LIGGGHTS into DIR and stop");
  c->add_flag("--no-bed-cache", args->no_cache, "settle the bed anew and do not store it");
  set_examples(*c,
               "  icedrill simulate --scenario examples/drilling/small.json -o run.h5 --threads 2\n"
               "  icedrill simulate -s examples/paper/reference.json --dry-run\n"
               "  icedrill simulate -s small.json -o run.h5 --json\n"
               "  icedrill simulate -s small.json -o run.h5 --series-csv series.csv\n"
               "  icedrill simulate -s small.json -o run.h5 --stop-time 0.5 --checkpoint-at 0.5\n"
               "  icedrill simulate -s small.json -o run.h5 --restart run.h5.checkpoint\n"
               "  icedrill simulate -s ref.json -o free.h5 --restart run.h5.checkpoint --thaw "
               "--stop-time 44");
  c->callback([args] { run(*args); });
}

}  // namespace

ICEDRILL_COMMAND(simulate, 40, setup);

}  // namespace icedrill::apps
