// The scenario file (docs/scenario.md): one JSON document with the sections bed, materials
// {soil, drill}, drill, protocol, solver, output (parsed and validated here, in SI), and heat
// and environment (kept verbatim for the heat side, which validates them). Every error names
// the dotted key and the offending value.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/auger.h"
#include "icedrill/engine/drill_motion.h"
#include "icedrill/engine/material.h"

namespace icedrill::engine {

// Keys of materials.soil / materials.drill that belong to the heat side: accepted here and
// left for it to validate (extend this list when the heat side adds a key).
inline constexpr std::string_view kThermalMaterialKeys[] = {"thermal_conductivity",
                                                            "specific_heat",
                                                            "initial_temperature_c",
                                                            "moisture_content",
                                                            "emissivity",
                                                            "k_model",
                                                            "cp_model",
                                                            "real_shear_modulus",
                                                            "real_youngs_modulus"};

struct BedZone {
  double outer_radius = 0.0;  // zone holds particles with centre distance < this [m]
  double radius_min = 0.0, radius_max = 0.0;  // particle radius range [m]
};

struct BedSpec {
  double bucket_radius = 0.0225;   // m
  double depth = 0.090;            // target settled depth [m]
  double packing_fraction = 0.56;  // used to size the particle count from the depth
  long long particles = 0;         // explicit count (0: from depth and packing)
  std::uint64_t seed = 1;
  std::vector<BedZone> zones;
  double settle_gravity = 9.81;           // accelerated settling [m/s²]
  double settle_ke_per_particle = 1e-10;  // J; "at rest" below this mean kinetic energy
  double settle_max_time = 2.0;           // s of simulated settling before giving up
  double relax_time = 0.02;               // s at the run's gravity after settling
  bool cache = true;
  std::string cache_dir = ".icedrill-cache";
  bool start_at_rest = false;      // zero velocities and contact history before the run
  bool freeze = false;             // hold far-field particles still during drilling
  double freeze_radius = 0.0175;   // m from the axis; beyond it particles are frozen
  double freeze_below = 0.010;     // m below the final bit depth; deeper ones are frozen
  bool freeze_follow = false;      // freeze_below counts from the bit's current depth instead
  double freeze_thaw_step = 1e-4;  // m of bit travel by which the followed limit moves
};

struct DrillSpec {
  std::string geometry = "auger";  // "auger" | "stl"
  AugerGeometry auger;
  std::string stl_file;  // resolved relative to the scenario file
  double stl_scale = 1.0;
  int elements = 30;
  double start_gap = 0.0;  // m between the bit and the bed surface at t = 0
  // How many of the highest spheres reaching into the drill's footprint are removed from the
  // settled bed before drilling (strays standing above the surface); the tip then starts at
  // the highest of the others. 0: none removed.
  int start_trim = 0;
};

struct SolverSpec {
  double timestep = 0.0;           // s; 0 = timestep_fraction × Rayleigh time
  double timestep_fraction = 0.2;  // of the smallest particle's Rayleigh time
  double skin = 0.0004;            // m
  double gravity = 1.62;           // m/s²
  int reorder_every = 25;          // list rebuilds between Morton re-orderings
  DampingModel damping = DampingModel::kCalibrated;
  double max_speed = 5.0;              // m/s; a faster particle is a runaway
  bool drill_rolling_relative = true;  // rolling resistance on spin relative to the drill
};

struct OutputSpec {
  double series_interval = 0.01;     // s
  double snapshot_interval = 1.0;    // s (0: none)
  double checkpoint_interval = 0.0;  // s (0: only on failure)
  bool xdmf = true;
};

struct Scenario {
  core::Json doc;      // the whole document as read (for /meta and the heat side)
  std::string source;  // file name for messages
  std::string name;
  BedSpec bed;
  Material soil, drill_material;
  DrillSpec drill;
  double rpm = 200.0;
  double feed = 40.0 / 60000.0;  // m/s
  std::vector<MotionPhase> phases;
  SolverSpec solver;
  OutputSpec output;

  double duration() const;  // s, sum of the phases
  double min_radius() const;
  double max_radius() const;
  double rayleigh_dt() const;  // of the smallest particle
  double safe_dt() const { return 0.3 * rayleigh_dt(); }
  double dt() const;  // the step the run uses
};

Scenario parse_scenario(const core::Json& doc, const std::string& source);
Scenario read_scenario(const std::string& path);

// Sets a dotted path ("materials.soil.friction") in a JSON document, creating objects.
void set_dotted(core::Json& doc, const std::string& path, const core::Json& value);

}  // namespace icedrill::engine
