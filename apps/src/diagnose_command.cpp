// `icedrill diagnose`: compare a rig recording with the simulation of its scenario, locate the
// mismatch, and (once the engine's simulator adapter is wired) name and refit the missing
// physics. Thin: parse, call icedrill_diagnose, print.
#include <filesystem>
#include <iostream>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/error.h"
#include "icedrill/diagnose/candidate.h"
#include "icedrill/diagnose/locate.h"
#include "icedrill/diagnose/recording.h"
#include "icedrill/diagnose/report.h"
#include "icedrill/diagnose/scenario_view.h"
#include "icedrill/diagnose/series.h"

namespace icedrill::apps {
namespace {

struct DiagnoseArgs {
  std::string recording, scenario, out, run, baseline, candidates;
  bool json = false;
};

void run_diagnose(const DiagnoseArgs& a) {
  using namespace diagnose;
  const Recording rec = read_recording(a.recording);
  const ScenarioSensors scen = read_scenario_sensors(a.scenario);
  check_against_scenario(rec, scen);
  // Validate the candidate list now, so that a typo fails before any simulation.
  const std::vector<Candidate> candidates =
      select_candidates(default_candidate_library(), a.candidates);
  if (!a.run.empty() && a.baseline.empty()) {
    throw core::InputError("reading --run " + a.run + " needs the engine's run-file reader",
                           "this build of icedrill diagnose",
                           "export the baseline series to CSV (docs/recording.md) and pass it "
                           "with --baseline");
  }
  if (a.baseline.empty()) {
    throw core::InputError("no baseline simulation", "icedrill diagnose",
                           "give --baseline base.csv (the simulated series in the recording "
                           "format); re-simulating the scenario needs the engine adapter, not "
                           "in this build");
  }
  const Recording base_rec = read_recording(a.baseline);
  const Series base = series_from_recording(base_rec);
  const auto predicted = on_recording_times(base, rec, a.baseline);
  const LocateResult located = locate(rec, predicted);
  const std::string note =
      "attribution of " + std::to_string(candidates.size()) +
      " candidates needs re-simulation through the engine (thermal lanes or replay), which this "
      "build does not have; the windows below are against the given baseline";
  const DiagnosisReport report = make_report(rec, predicted, located, note);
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
      "missing physics");
  cmd->add_option("--recording", args->recording, "recording CSV (docs/recording.md)")->required();
  cmd->add_option("--scenario", args->scenario, "the scenario the recording is compared with")
      ->required();
  cmd->add_option("-o,--output", args->out, "output folder (diagnosis.json, report.md, figure.csv)")
      ->required();
  cmd->add_option("--run", args->run, "baseline run.h5 of the scenario (engine output)");
  cmd->add_option("--baseline", args->baseline,
                  "baseline series as CSV in the recording format (instead of --run)");
  cmd->add_option("--candidates", args->candidates,
                  "comma-separated candidate names, or 'all' (default; docs/diagnose.md)");
  cmd->add_flag("--json", args->json, "print diagnosis.json on stdout");
  set_examples(*cmd,
               "  icedrill diagnose --recording rig.csv --scenario small.json --baseline base.csv "
               "-o diag\n"
               "  icedrill diagnose --recording rig.csv --scenario small.json --baseline base.csv "
               "-o diag --candidates convection,sensor_lag --json\n");
  cmd->callback([args] { run_diagnose(*args); });
}

}  // namespace

ICEDRILL_COMMAND(diagnose, 80, setup_diagnose_command);

}  // namespace icedrill::apps
