// `icedrill diagnose`: compare a rig recording with the simulation of its scenario, locate the
// mismatch, name the missing physics and refit it by re-simulating through the engine (thermal
// replay of one mechanical run, docs/diagnose.md). Thin: parse, call icedrill_diagnose, print.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/attribution.h"
#include "icedrill/diagnose/candidate.h"
#include "icedrill/diagnose/engine_simulator.h"
#include "icedrill/diagnose/locate.h"
#include "icedrill/diagnose/recording.h"
#include "icedrill/diagnose/report.h"
#include "icedrill/diagnose/run_file_series.h"
#include "icedrill/diagnose/scenario_view.h"
#include "icedrill/diagnose/series.h"
#include "icedrill/engine/scenario.h"

namespace icedrill::apps {
namespace {

struct DiagnoseArgs {
  std::string recording, scenario, out, run, baseline, candidates, export_lanes;
  int threads = 1;
  int window = 10;
  int realisations = 0;
  bool no_timing = false;
  bool no_bed_null = false;
  bool plain_whiteness = false;
  bool split_groups = false;
  bool noise_only_rmse_check = false;
  bool no_local_change_check = false;
  bool local_change_fixed = false;
  double local_change_factor = 1.5;
  bool linear_timing = false;
  int member_replays = 2;
  double step_scale = 1.0;
  bool json = false;
};

// The stored mechanical run at `path` when it exists (and belongs to the scenario's
// mechanics), else a new one, saved there when a path is given.
std::shared_ptr<diagnose::MechanicalTrace> obtain_trace(const core::Json& scenario,
                                                        const std::string& source,
                                                        const std::string& path,
                                                        const DiagnoseArgs& a, bool& reused) {
  using namespace diagnose;
  const std::string key = mechanics_key(scenario);
  reused = !path.empty() && std::filesystem::exists(path);
  if (reused) return std::make_shared<MechanicalTrace>(load_trace(path, key));
  TraceOptions topt;
  topt.threads = a.threads;
  topt.window = a.window;
  auto trace = std::make_shared<MechanicalTrace>(record_trace(scenario, source, topt));
  if (!path.empty()) save_trace(*trace, path);
  return trace;
}

// One mechanical run a diagnosis needs: the scenario (the recording's, or a bed realisation
// of it), where it is stored, and what came of it.
struct TraceJob {
  core::Json scenario;
  std::string path;
  std::shared_ptr<diagnose::MechanicalTrace> trace;
  bool reused = false;
};

// Obtains every job's trace. With one job it gets all --threads; with several (a bed-realisation
// ensemble) the jobs run side by side, one thread each, on min(--threads, jobs) workers: one
// mechanical run scales less than linearly with threads, separate runs do not share anything.
void obtain_traces(std::vector<TraceJob>& jobs, const DiagnoseArgs& a) {
  if (jobs.size() == 1) {
    jobs[0].trace = obtain_trace(jobs[0].scenario, a.scenario, jobs[0].path, a, jobs[0].reused);
    return;
  }
  DiagnoseArgs one = a;
  one.threads = 1;
  const std::size_t workers = std::min<std::size_t>(std::size_t(a.threads), jobs.size());
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(jobs.size());
  std::mutex log;
  auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < jobs.size();) {
      try {
        if (k > 0) {
          const std::lock_guard<std::mutex> lock(log);
          std::cerr << "icedrill diagnose: bed realisation " << k << " of " << jobs.size() - 1
                    << " (seed " << jobs[k].scenario.at("bed").at("seed").get<std::uint64_t>()
                    << ")\n";
        }
        jobs[k].trace = obtain_trace(jobs[k].scenario, a.scenario, jobs[k].path,
                                     workers > 1 ? one : a, jobs[k].reused);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// Bed seed of realisation k (k = 1, 2, ...): far from the scenario's own seed and from the
// small seeds people pick by hand, so that an ensemble member does not repeat a bed the
// recording was made on.
std::uint64_t realisation_seed(const core::Json& scenario, int k) {
  std::uint64_t seed = 1;
  if (scenario.contains("bed") && scenario["bed"].contains("seed") &&
      scenario["bed"]["seed"].is_number_unsigned())
    seed = scenario["bed"]["seed"].get<std::uint64_t>();
  return seed + 1000u * static_cast<std::uint64_t>(k);
}

// --realisation-step-scale: the member's timestep is the scenario's times `scale` (its
// solver.timestep_s when it gives one, else its timestep fraction or the engine's default).
void scale_timestep(core::Json& scenario, double scale) {
  core::Json& solver = scenario["solver"];
  if (solver.contains("timestep_s") && solver["timestep_s"].is_number())
    solver["timestep_s"] = scale * solver["timestep_s"].get<double>();
  else
    solver["timestep_fraction"] =
        scale * (solver.contains("timestep_fraction") && solver["timestep_fraction"].is_number()
                     ? solver["timestep_fraction"].get<double>()
                     : engine::SolverSpec{}.timestep_fraction);
}

void export_lanes(const DiagnoseArgs& a) {
  if (a.out.empty())
    throw core::InputError("--export-lanes needs -o DIR", "icedrill diagnose",
                           "give the folder for the lanes' CSV files");
  const auto lanes = diagnose::read_run_heat_series(a.export_lanes);
  core::make_output_folder(a.out);
  core::Json written = core::Json::array();
  for (const auto& [name, series] : lanes) {
    const std::string path = (std::filesystem::path(a.out) / (name + ".csv")).string();
    write_output(path, diagnose::series_to_csv(series));
    written.push_back(path);
  }
  if (a.json) {
    print_json(core::Json{{"lanes", written}});
  } else {
    for (const auto& p : written) std::cout << p.get<std::string>() << "\n";
  }
}

void run_diagnose(const DiagnoseArgs& a) {
  using namespace diagnose;
  if (!a.export_lanes.empty()) {
    export_lanes(a);
    return;
  }
  if (a.recording.empty() || a.scenario.empty() || a.out.empty())
    throw core::InputError("--recording, --scenario and -o are required", "icedrill diagnose",
                           "see icedrill diagnose --help");
  if (a.threads < 1 || a.window < 1)
    throw core::InputError("--threads and --window must be at least 1", "icedrill diagnose",
                           "give positive counts");
  if (a.member_replays < 0 || a.member_replays > 5)
    throw core::InputError("--member-replays " + std::to_string(a.member_replays),
                           "icedrill diagnose", "give 0 (off) to 5");
  if (a.realisations < 0 || a.realisations == 1 || a.realisations > 16)
    throw core::InputError("--realisations " + std::to_string(a.realisations), "icedrill diagnose",
                           "give 0 (none) or 2 to 16 other bed seeds (a spread needs at least "
                           "three beds)");
  if (!(a.local_change_factor > 0.0 && a.local_change_factor < 1e3))
    throw core::InputError("--local-change-factor " + std::to_string(a.local_change_factor),
                           "icedrill diagnose", "give a positive factor below 1000 (default 1.5)");
  if (!(a.step_scale >= 0.25 && a.step_scale <= 1.0))
    throw core::InputError("--realisation-step-scale " + std::to_string(a.step_scale),
                           "icedrill diagnose", "give a factor from 0.25 to 1 (1: off)");
  // Everything that can be wrong with the inputs is checked before any simulation.
  const Recording rec = read_recording(a.recording);
  const core::Json scenario = core::read_json_file(a.scenario);
  const ScenarioSensors scen = scenario_sensors(scenario, a.scenario);
  check_against_scenario(rec, scen);
  const std::vector<Candidate> candidates =
      select_candidates(default_candidate_library(), a.candidates);

  if (!a.baseline.empty()) {
    // Locate only, against a baseline series given as CSV.
    const Recording base_rec = read_recording(a.baseline);
    const Series base = series_from_recording(base_rec);
    const auto predicted = on_recording_times(base, rec, a.baseline);
    const LocateResult located = locate(rec, predicted);
    const std::string note =
        "locate only: the baseline was given as a CSV series, so no candidate was re-simulated "
        "(omit --baseline to diagnose through the engine)";
    const DiagnosisReport report = make_report(rec, predicted, located, note);
    const std::string figure_note = write_report(a.out, report);
    if (!figure_note.empty()) std::cerr << "icedrill: warning: " << figure_note << "\n";
    if (a.json) {
      print_json(report.json);
    } else {
      std::cout << report.markdown;
    }
    return;
  }

  // The mechanical runs: the scenario's (stored with --run, reused when it exists, or made
  // now) and the bed-realisation ensemble's, the same scenario on other packing seeds (stored
  // beside it as RUN.realisation-K).
  std::vector<TraceJob> jobs(std::size_t(a.realisations) + 1);
  jobs[0].scenario = scenario;
  jobs[0].path = a.run;
  for (int k = 1; k <= a.realisations; ++k) {
    TraceJob& j = jobs[std::size_t(k)];
    j.scenario = scenario;
    j.scenario["bed"]["seed"] = realisation_seed(scenario, k);
    if (k % 2 == 0 && a.step_scale != 1.0) scale_timestep(j.scenario, a.step_scale);
    j.path = a.run.empty() ? "" : a.run + ".realisation-" + std::to_string(k);
  }
  obtain_traces(jobs, a);
  const std::shared_ptr<MechanicalTrace> trace = jobs[0].trace;
  const bool reused = jobs[0].reused;
  if (trace->end_time + 0.5 * rec.median_step() < rec.end())
    throw core::InputError("the recording runs to " + std::to_string(rec.end()) +
                               " s but the stored run ends at " + std::to_string(trace->end_time) +
                               " s",
                           a.run.empty() ? a.scenario : a.run, "give the run of this scenario");
  EngineSimulator sim(scenario, a.scenario, trace);
  {
    // A recorded sensor must have a simulated value over the whole recording (the sample
    // region is empty until the bit is deep enough).
    const auto base = on_recording_times(sim.run({}), rec, a.scenario);
    for (const auto& [sensor, values] : base) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i]))
          throw core::InputError("the simulation has no value for sensor '" + sensor +
                                     "' at t = " + std::to_string(rec.time_s[i]) + " s",
                                 a.recording,
                                 "record sensors the scenario simulates throughout (the sample "
                                 "region is empty before the bit reaches it)");
      }
    }
  }
  std::vector<std::unique_ptr<EngineSimulator>> member_sims;
  double realisation_cpu_s = 0.0;
  int realisations_reused = 0;
  for (std::size_t k = 1; k < jobs.size(); ++k) {
    const TraceJob& j = jobs[k];
    if (j.trace->end_time + 0.5 * rec.median_step() < rec.end())
      throw core::InputError("the stored realisation " + std::to_string(k) + " ends at " +
                                 std::to_string(j.trace->end_time) + " s",
                             j.path, "delete it and let icedrill diagnose --run write it again");
    realisations_reused += j.reused ? 1 : 0;
    realisation_cpu_s += j.reused ? 0.0 : j.trace->mechanical_cpu_s;
    member_sims.push_back(std::make_unique<EngineSimulator>(j.scenario, a.scenario, j.trace));
    // As for the primary bed: every recorded sensor needs a value on every recording time
    // (another packing can leave the sample region empty for longer).
    for (const auto& [sensor, values] :
         on_recording_times(member_sims.back()->run({}), rec, j.path)) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i]))
          throw core::InputError("bed realisation " + std::to_string(k) + " (seed " +
                                     std::to_string(realisation_seed(scenario, int(k))) +
                                     ") has no value for sensor '" + sensor +
                                     "' at t = " + std::to_string(rec.time_s[i]) + " s",
                                 a.recording,
                                 "record sensors every bed simulates throughout, or diagnose "
                                 "without --realisations");
      }
    }
  }
  AttributionOptions options;
  options.realisation_timing = !a.no_timing;
  options.member_replays = a.member_replays;
  options.bed_null = !a.no_bed_null;
  options.linear_timing = a.linear_timing;
  options.whiteness_after_ar = !a.plain_whiteness;
  options.name_whole_group = !a.split_groups;
  options.bed_floor_check = !a.noise_only_rmse_check;
  options.local_change_check = !a.no_local_change_check;
  options.local_change_pseudo = !a.local_change_fixed;
  options.local_change_factor = a.local_change_factor;
  std::vector<Simulator*> members;
  for (const auto& m : member_sims) members.push_back(m.get());
  const Attribution att = attribute(rec, sim, candidates, options, members);
  double member_cpu_s = 0.0;
  for (const auto& m : member_sims) member_cpu_s += m->replay_cpu_s();
  DiagnosisReport report = make_report(rec, att);
  report.json["engine"] = {{"particles", trace->context.radius.size()},
                           {"replay_steps", trace->steps.size()},
                           {"window_thermal_steps", trace->window},
                           {"trace_bytes", trace->bytes()},
                           {"trace_reused", reused},
                           {"mechanical_cpu_s", reused ? 0.0 : trace->mechanical_cpu_s},
                           {"replays", sim.replays()},
                           {"lanes_replayed", sim.lanes_replayed()},
                           {"replay_cpu_s", sim.replay_cpu_s()},
                           {"realisations", a.realisations},
                           {"realisation_step_scale", a.step_scale},
                           {"realisations_reused", realisations_reused},
                           {"member_replays", a.member_replays},
                           {"bed_null", !a.no_bed_null},
                           {"linear_timing", a.linear_timing},
                           {"whiteness_after_ar", !a.plain_whiteness},
                           {"name_whole_group", !a.split_groups},
                           {"bed_floor_check", !a.noise_only_rmse_check},
                           {"local_change_check", !a.no_local_change_check},
                           {"local_change_null", a.local_change_fixed ? "fixed" : "pseudo"},
                           {"local_change_factor", a.local_change_factor},
                           {"realisation_replay_cpu_s", member_cpu_s},
                           {"realisation_mechanical_cpu_s", realisation_cpu_s}};
  const std::string figure_note = write_report(a.out, report);
  if (!figure_note.empty()) std::cerr << "icedrill: warning: " << figure_note << "\n";
  if (a.json) {
    print_json(report.json);
  } else {
    std::cout << report.markdown;
  }
}

void setup_diagnose_command(CLI::App& root) {
  auto args = std::make_shared<DiagnoseArgs>();
  CLI::App* cmd = root.add_subcommand(
      "diagnose",
      "compare a simulation with a rig recording, locate the mismatch, name the "
      "missing physics and refit it");
  cmd->add_option("--recording", args->recording, "recording CSV (docs/recording.md)");
  cmd->add_option("--scenario", args->scenario, "the scenario the recording is compared with");
  cmd->add_option("-o,--output", args->out,
                  "output folder (diagnosis.json, report.md, figure.png, figure.csv)");
  cmd->add_option("--run", args->run,
                  "stored mechanical run of the scenario (diagnose trace file): reused when it "
                  "exists, written there when it does not");
  cmd->add_option("--baseline", args->baseline,
                  "locate only, against a baseline series given as CSV in the recording format");
  cmd->add_option("--candidates", args->candidates,
                  "comma-separated candidate names, or 'all' (default; docs/diagnose.md)");
  cmd->add_option("-t,--threads", args->threads, "threads for the mechanical run")
      ->capture_default_str();
  cmd->add_option("--window", args->window,
                  "thermal steps merged per replay step of the stored run")
      ->capture_default_str();
  cmd->add_option("--realisations", args->realisations,
                  "other bed seeds to simulate the baseline on (0, or 2-16): their spread is "
                  "the packing randomness a mismatch must exceed (docs/diagnose.md)")
      ->capture_default_str();
  cmd->add_flag("--no-timing", args->no_timing,
                "with --realisations: leave out the contact-timing term (a bed's delay as its "
                "own random effect; docs/diagnose.md)");
  cmd->add_flag("--linear-timing", args->linear_timing,
                "with --realisations: a bed's delay to first order (-delay x slope) instead of "
                "the exact shift of the prediction (docs/diagnose.md)");
  cmd->add_flag("--plain-whiteness", args->plain_whiteness,
                "the refit's Ljung-Box test on its innovations themselves, not after an AR(p) "
                "fit of them (the check before session 16; docs/diagnose.md)");
  cmd->add_flag("--split-groups", args->split_groups,
                "name a single member of a declared group when it beats the others by more "
                "than the group margin (6 delta BIC), instead of the group (the naming before "
                "session 17; docs/diagnose.md)");
  cmd->add_flag("--noise-only-rmse-check", args->noise_only_rmse_check,
                "with --realisations: hold the refit's RMSE to 1.5 x the noise sd alone, not to "
                "1.5 x the larger of it and the bed floor (what a recording from another "
                "member's bed leaves; the check before session 18; docs/diagnose.md)");
  cmd->add_flag("--no-local-change-check", args->no_local_change_check,
                "with --realisations: answer 'no significant missing physics' even when the "
                "residual changes faster than any bed's pseudo-recording does (a short pulse), "
                "instead of 'unexplained' (the answer before session 21; docs/diagnose.md 'A "
                "change no bed makes')");
  cmd->add_flag("--local-change-fixed", args->local_change_fixed,
                "with --realisations: the local-change limit as factor x the members' largest "
                "change + 4 x the statistic's noise sd (session 19), not factor x the largest "
                "over the members' pseudo-recordings (deviation + noise of the residual's own "
                "autocorrelation and size)");
  cmd->add_option("--local-change-factor", args->local_change_factor,
                  "with --realisations: the local-change limit's factor (default 1.5)");
  cmd->add_flag("--no-bed-null", args->no_bed_null,
                "with --realisations: name the winner on delta BIC > 10 alone, without checking "
                "it against what each bed alone gives it (the bed null; docs/diagnose.md)");
  cmd->add_option("--member-replays", args->member_replays,
                  "with --realisations: fits repeated per candidate with its own move to the "
                  "beds' mean, replayed on every bed at its estimate (0: the baseline's move; "
                  "docs/diagnose.md)")
      ->capture_default_str();
  cmd->add_option("--realisation-step-scale", args->step_scale,
                  "with --realisations: every second member runs at this multiple of the "
                  "scenario's timestep, so that the beds' spread holds the discretisation's "
                  "share too (1: off; docs/diagnose.md)")
      ->capture_default_str();
  cmd->add_option("--export-lanes", args->export_lanes,
                  "write every heat lane of an icedrill simulate run.h5 as a recording-format "
                  "CSV into -o DIR and stop");
  cmd->add_flag("--json", args->json, "print diagnosis.json on stdout");
  set_examples(*cmd,
               "  icedrill diagnose --recording rig.csv --scenario small.json -o diag --threads 2\n"
               "  icedrill diagnose --recording rig.csv --scenario small.json --run small.trace "
               "-o diag --candidates convection,sensor_lag --json\n"
               "  icedrill diagnose --recording rig.csv --scenario small.json --run small.trace "
               "--realisations 3 -o diag\n"
               "  icedrill diagnose --recording rig.csv --scenario small.json --baseline base.csv "
               "-o diag\n"
               "  icedrill diagnose --export-lanes run.h5 -o lanes\n");
  cmd->callback([args] { run_diagnose(*args); });
}

}  // namespace

ICEDRILL_COMMAND(diagnose, 80, setup_diagnose_command);

}  // namespace icedrill::apps
