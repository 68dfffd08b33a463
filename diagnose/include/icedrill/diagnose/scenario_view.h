// The little a diagnosis needs to know about a scenario before any simulation: how long the
// protocol runs and which sensors the simulation produces. Provisional reading of the scenario
// JSON until docs/scenario.md and docs/run-file.md (engine branches) fix the key names.
#pragma once

#include <string>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/recording.h"

namespace icedrill::diagnose {

// Duration: `protocol.duration_s`, or the sum of `protocol.phases[].duration_s`.
// Sensors: bit (sensor reading), bit_element, sample (sample-region mean), sample_min,
// sample_max, sample_peak, element_0 .. element_<N-1> with N = drill.elements (default 30).
ScenarioSensors scenario_sensors(const core::Json& scenario, const std::string& source);
ScenarioSensors read_scenario_sensors(const std::string& path);

}  // namespace icedrill::diagnose
