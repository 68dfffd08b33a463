// The campaign's map file (docs/campaign.md): binds each design factor to a scenario
// parameter by dotted path, with a linear unit conversion, and says which response times the
// results table reports. It also classifies a path as thermal (a lane may vary it) or
// mechanical (a point that varies it needs its own run and its own bed).
#pragma once

#include <string>
#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::engine::campaign {

inline constexpr int kMapSchemaVersion = 1;

struct Binding {
  std::string factor;  // design column name
  std::string path;    // dotted scenario path ("materials.soil.thermal_conductivity")
  double scale = 1.0;  // scenario value = scale · factor value + offset
  double offset = 0.0;
  bool thermal = false;  // a lane may set it (see is_thermal_path)
  // Scenario value for a design value.
  double to_scenario(double design_value) const { return scale * design_value + offset; }
};

struct ParameterMap {
  std::vector<Binding> bindings;
  std::vector<double> times_s{80.0};   // response times for bit_c@Ts / sample_c@Ts
  std::string seed_path = "bed.seed";  // what --replicate-seeds varies
  core::Json to_json() const;
};

// Parses a map document; InputError naming `source` and the key on any problem.
ParameterMap parse_parameter_map(const core::Json& doc, const std::string& source);
ParameterMap read_parameter_map(const std::string& path);

// True for paths the heat side lets a lane set (environment.*, the thermal keys of
// materials.soil / materials.drill, heat.* except the keys shared by all lanes).
bool is_thermal_path(const std::string& path);

// Checks every binding against a scenario document: the path must name an existing number
// (an unknown parameter is an InputError naming the map, the factor and the path).
void check_against_scenario(const ParameterMap& map, const core::Json& scenario,
                            const std::string& map_source, const std::string& scenario_source);

// Physical range of a scenario parameter, checked for every design value before anything
// runs (a negative conductivity is rejected here, not halfway through a campaign).
// InputError naming `where`, the path, the value and the allowed range.
void check_physical_range(const std::string& path, double value, const std::string& where);

// Reads a dotted path; nullptr when any part is missing.
const core::Json* find_dotted(const core::Json& doc, const std::string& path);

}  // namespace icedrill::engine::campaign
