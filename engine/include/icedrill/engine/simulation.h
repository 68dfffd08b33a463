// The simulation driver behind `icedrill simulate`: prepares (or loads) the settled bed,
// places the drill on the surface, runs the phases with the mechanics, drives the heat side
// through ThermalCoupling when the scenario has heat, records series and snapshots into the
// run file, checkpoints, and stops with a clear error on runaway motion.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/dem.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/thermal_coupling.h"

namespace icedrill::engine {

struct RunOptions {
  int threads = 1;
  bool progress = false;  // progress bar on stderr (only drawn on a terminal)
  std::string output;     // run.h5 path; empty: no file
  std::string version = "0.0.0";
  std::string restart;  // checkpoint to continue from (same scenario, same threads)
  // With restart: thaw the checkpoint's whole frozen far field before the first step and
  // freeze nothing after (the freeze's effect measured from a common state).
  bool thaw = false;
  double stop_time = -1.0;  // end the run early at this simulated time (< 0: full run)
  bool heat = true;         // drive the heat side when the scenario has heat
  // Writes a checkpoint at this simulated time (< 0: none); for tests and long runs.
  double checkpoint_at = -1.0;
  std::string checkpoint_path;  // default: <output>.checkpoint
  std::string series_csv;       // also write the time series as CSV here (empty: no)
  // Called after each checkpoint is written, with the simulated time reached and the run's
  // end time (progress of long runs, e.g. inside a campaign).
  std::function<void(double t, double t_end)> on_checkpoint;
};

struct RunSummary {
  std::size_t particles = 0;
  std::int64_t steps = 0;  // steps taken by this invocation
  double simulated_time = 0.0, wall_time = 0.0, dt = 0.0;
  double loop_time = 0.0;           // wall time of the stepping loop alone (no bed preparation) [s]
  double loop_cpu_time = 0.0;       // CPU time of the process over the loop, all threads [s]
  double final_depth = 0.0;         // bit depth below the bed surface at the end [m]
  double mean_torque = 0.0;         // over the last 10 % of the samples [N·m]
  double mean_couple_torque = 0.0;  // of which from rolling couples (same window) [N·m]
  double mean_force = 0.0;          // same window [N]
  double work = 0.0;                // drive work [J]
  double kinetic_energy = 0.0;      // at the end [J]
  double mean_coordination = 0.0;   // 2 × pair contacts / particles at the end
  std::int64_t rebuilds = 0;        // neighbour-list rebuilds during this invocation's steps
  bool bed_from_cache = false;
  double bed_top = 0.0;
  double bed_surface = 0.0;     // mean of the top 2 % of particle tops [m]
  std::size_t bed_trimmed = 0;  // spheres removed by drill.start_trim
  std::size_t frozen = 0;
  std::size_t thawed = 0;  // frozen particles freed as the bit came near (bed.freeze.follow_drill)
  bool heat = false;
  core::Json heat_summary;  // the heat side's per-lane results (null without heat)
  core::Json to_json() const;
};

// The drill of a scenario with its tip `gap` above the bed surface at t = 0.
DrillSettings drill_settings(const Scenario& sc, double bed_top);
namespace heat {
struct MechanicalContext;
}
// What the heat side is told of the mechanics at t = 0 (moduli, mechanical step, drill
// geometry, bucket, bed top, radius and mass per particle in the order of `p`): the one
// construction for icedrill simulate and for the diagnosis's recording driver.
heat::MechanicalContext mechanical_context(const Scenario& sc, const Particles& p, double bed_top);

// Particles to freeze for the scenario's far-field option (1 = frozen).
std::vector<std::uint8_t> far_field_mask(const Scenario& sc, const Particles& p, double bed_top);
// With bed.freeze.follow_drill: the z below which particles stay frozen at time t —
// freeze_below under the deepest tip position so far, moved in whole thaw steps of travel.
double followed_freeze_limit(const Scenario& sc, const DrillMotion& motion, double t);

RunSummary run_simulation(const Scenario& sc, const RunOptions& opt);

}  // namespace icedrill::engine
