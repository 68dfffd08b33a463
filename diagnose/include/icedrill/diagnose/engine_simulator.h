// The engine behind a diagnosis: the scenario's mechanics is run once and its mechanical trace
// (what the mechanics hands the heat side: per-contact ∫a dt and dissipated energy, the drive
// work, particle and drill positions) is kept, merged over windows of thermal steps so that it
// stays small; every re-simulation is then a thermal replay of that trace through the engine's
// own heat model, with one thermal lane per requested setting (run_batch = the lanes of one
// replay). docs/diagnose.md, "Engine simulator".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/series.h"
#include "icedrill/diagnose/simulator.h"
#include "icedrill/engine/heat/heat_model.h"
#include "icedrill/engine/thermal_coupling.h"

namespace icedrill::diagnose {

// One replay step: the thermal steps of one window merged (∫a dt and energies summed per
// contact, drive work summed, mean powers time-weighted), positions at the window's end.
// Particle indices are ORIGINAL particle ids, so the trace is independent of the mechanics'
// re-orderings.
struct TraceStep {
  struct Pair {
    std::int32_t i = 0, j = 0;
    double radius_time = 0.0, energy = 0.0;
  };
  struct Drill {
    std::int32_t particle = 0, element = 0;
    double radius_time = 0.0, energy = 0.0;
  };
  struct Wall {
    std::int32_t particle = 0, wall = 0;
    double radius_time = 0.0;
  };
  double t0 = 0.0, dt = 0.0;
  double drive_work = 0.0, torque_omega_mean = 0.0, mean_omega = 0.0;
  std::vector<Pair> pairs;
  std::vector<Drill> drill;
  std::vector<Wall> walls;
  engine::DrillView drill_view;
  std::vector<double> x, y, z;  // particle centres at the step's end, by original id
};

struct MechanicalTrace {
  // The scenario's mechanical part (everything but heat, environment, thermal material keys,
  // name, description and output) as canonical JSON: a stored trace is reused only for the
  // same mechanics.
  std::string mechanics_key;
  int window = 1;                     // thermal steps merged per replay step
  double thermal_dt = 0.0;            // s, the scenario's thermal step
  double end_time = 0.0;              // s
  double mechanical_cpu_s = 0;        // CPU time of the mechanical run that made the trace
  engine::MechanicalContext context;  // radius, mass by original id
  std::vector<std::int32_t> material;
  std::vector<double> x0, y0, z0;  // positions at t = 0
  engine::DrillView drill0;
  std::vector<TraceStep> steps;

  std::size_t bytes() const;  // memory the steps hold (for the report)
};

struct TraceOptions {
  int threads = 1;
  // Thermal steps merged into one replay step (1: exact replay). The default 10 turns the
  // small example's 0.5 ms thermal step into 5 ms replay steps (docs/diagnose.md gives the
  // replay-against-inline error).
  int window = 10;
};

// The mechanical part of a scenario as canonical JSON (see MechanicalTrace::mechanics_key).
std::string mechanics_key(const core::Json& scenario);

// Runs the scenario's mechanics once (the same driver steps as `icedrill simulate`, without
// the run file) and records its trace. When `inline_lanes` is given, the scenario's own heat
// model (all its lanes) runs inline as in `icedrill simulate`, and its series per lane are
// returned there (for the replay-against-inline check and for truth runs).
MechanicalTrace record_trace(const core::Json& scenario, const std::string& source,
                             const TraceOptions& options,
                             std::vector<Series>* inline_lanes = nullptr);

// The trace with every `factor` consecutive replay steps merged into one (as a recording with
// window × factor would have been made): for measuring the replay error against window size
// from one mechanical run.
MechanicalTrace coarsen_trace(const MechanicalTrace& trace, int factor);

// Thermal replay: a heat model built from `scenario` (its lanes) driven by the trace.
// Returns one series per lane.
std::vector<Series> replay_trace(const MechanicalTrace& trace, const core::Json& scenario,
                                 const std::string& source);

// The stored trace (binary, docs/diagnose.md "Trace file"); save is atomic. Loading checks the
// format and that the trace belongs to `expected_key` (InputError otherwise).
void save_trace(const MechanicalTrace& trace, const std::string& path);
MechanicalTrace load_trace(const std::string& path, const std::string& expected_key);

// Per-lane sensor series of a heat model (docs/recording.md sensor names) sampled now.
void sample_heat_model(const engine::HeatModel& model, double time_s, std::vector<Series>& out);

// Simulator over a trace: run_batch builds one lane per setting on top of the scenario's first
// lane (its baseline), with the setting's extra heat terms and values, and replays once.
class EngineSimulator final : public Simulator {
 public:
  EngineSimulator(core::Json scenario, std::string source,
                  std::shared_ptr<const MechanicalTrace> trace);
  Series run(const SimSettings& settings) override;
  std::vector<Series> run_batch(const std::vector<SimSettings>& sets) override;
  bool supports(const std::string& path) const override;
  bool supports_term(const std::string& term) const override;
  std::string describe() const override;

  // The scenario document with one lane per setting (what run_batch replays).
  core::Json lanes_document(const std::vector<SimSettings>& sets) const;
  int replays() const { return replays_; }
  int lanes_replayed() const { return lanes_; }
  double replay_cpu_s() const { return replay_cpu_s_; }

 private:
  core::Json scenario_;
  std::string source_;
  std::shared_ptr<const MechanicalTrace> trace_;
  core::Json base_set_;                  // the scenario's first lane's `set`
  std::vector<std::string> base_terms_;  // heat.terms of that lane
  int replays_ = 0, lanes_ = 0;
  double replay_cpu_s_ = 0.0;
};

// Whether a lane may set `path` (thermal parameters only; docs/heat.md, Lanes).
bool lane_settable(const std::string& path);

}  // namespace icedrill::diagnose
