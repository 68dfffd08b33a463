// Export of a scenario's settled bed and drill for LIGGGHTS 3.8 (bench/compare-liggghts.sh):
// a data file with every particle (atom_style granular), the auger as an ASCII STL placed
// where it starts, and a file of LIGGGHTS `variable` lines with the run's constants, so
// that both codes start from the same particles, law, materials, step and skin.
#pragma once

#include <string>

#include "icedrill/engine/scenario.h"

namespace icedrill::engine {

struct LiggghtsExport {
  std::size_t particles = 0;
  double bed_top = 0.0;
};

// Writes <dir>/bed.data, <dir>/auger.stl and <dir>/case.vars.
LiggghtsExport export_liggghts(const Scenario& sc, const std::string& dir, int threads);

}  // namespace icedrill::engine
