// Parsing of the scenario's thermal side: materials' thermal keys, `environment`, `heat`
// with its terms and lanes (dotted-path overrides restricted to thermal parameters).
#pragma once

#include <string>
#include <vector>

#include "heat_term.h"

namespace icedrill::engine::heat {

// Settings every lane shares (they decide the step, the probes or the geometry).
struct CommonSettings {
  double thermal_dt = 1e-3;     // s; 0: a thermal step every mechanical step
  double probe_interval = 0.1;  // s between recorded series points
  double safety = 0.5;          // stable sub-step = safety · min C / ΣG
  double sample_diameter = 0.021, sample_height = 0.030;
  double sample_offset = -1.0;  // m above the tip where the region starts; −1: one element
  double pitch = 0.010, flight_thickness = 0.0015;        // auger, for the element cross-sections
  double cross_section = -1.0, bit_cross_section = -1.0;  // m²; −1: from the geometry
  double drill_density = 7850.0;
};

struct HeatConfig {
  bool enabled = false;
  CommonSettings common;
  std::vector<LaneSettings> lanes;
};

HeatConfig parse_heat_config(const core::Json& scenario, const std::string& source);

// Whether a dotted path names a thermal parameter (lanes may set it). Otherwise `why` says
// what it is.
bool is_lane_settable(const std::string& path, std::string& why);

}  // namespace icedrill::engine::heat
