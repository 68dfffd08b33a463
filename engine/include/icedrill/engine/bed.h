// The packed bed: particles inserted zone by zone (small near the drill, larger outward),
// settled under gravity until they are at rest, and cached on disk under a key made of
// every mechanical parameter that shapes the bed, so that runs differing only in thermal
// parameters (or in rpm, feed, output) settle once.
#pragma once

#include <cstdint>
#include <string>

#include "icedrill/engine/dem.h"
#include "icedrill/engine/scenario.h"

namespace icedrill::engine {

struct PreparedBed {
  std::string state;  // Dem::save() of the settled bed (clock at 0)
  std::size_t particles = 0;
  double top_z = 0.0;           // drill_start_top(): where the drill's tip starts [m]
  double surface_z = 0.0;       // mean height of the bed surface (top 2 % of particle tops) [m]
  double kinetic_energy = 0.0;  // at the end of settling [J]
  bool from_cache = false;
  std::string cache_file;
  std::int64_t settle_steps = 0;
  double settle_wall_s = 0.0;
  std::size_t trimmed = 0;  // spheres removed by drill.start_trim
};

// Per-zone particle counts for the scenario (explicit count split by volume, or from depth).
std::vector<long long> zone_counts(const Scenario& sc);
// Loose, non-overlapping insertion on per-zone lattices (seeded, reproducible).
Particles insert_bed(const Scenario& sc);
// The highest particle top among the spheres that reach into the drill's footprint, the
// cylinder of radius `footprint` about the z axis: the drill, all of it inside that cylinder
// and above its tip, starts with its tip here and touches no particle. (Spheres whose centre
// lies just outside the cylinder count: measured by the centres alone, the bit's side would
// start inside such a sphere, whose overlap then releases its elastic energy at once.)
double drill_start_top(const Particles& p, double footprint);
// Flags (one per particle) the `count` spheres with the highest tops among those that reach
// into the footprint: what drill.start_trim removes before drilling.
std::vector<std::uint8_t> drill_start_strays(const Particles& p, double footprint, int count);
// The radius of the drill's footprint: the auger's outer radius, or for an STL drill the
// largest distance of a mesh vertex from its axis.
double drill_footprint(const Scenario& sc);
// Everything that shapes the settled bed, as canonical JSON text (hashed for the file name).
std::string bed_cache_key(const Scenario& sc);
// Loads the bed from the cache or inserts and settles it (and stores it when caching is on),
// then removes drill.start_trim strays (after the cache: the trim is not part of its key).
PreparedBed prepare_bed(const Scenario& sc, int threads, bool progress);
// The settled bed as cached, nothing removed.
PreparedBed prepare_settled_bed(const Scenario& sc, int threads, bool progress);
// A Dem over a bed state with the scenario's container and an optional drill.
Dem make_dem(const Scenario& sc, const std::string& state, int threads, DrillSettings drill,
             bool accumulate_heat, bool accumulate_power = true);
ContainerSettings container_of(const Scenario& sc);

}  // namespace icedrill::engine
