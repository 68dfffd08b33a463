#include "icedrill/diagnose/scenario_view.h"

#include "icedrill/core/error.h"

namespace icedrill::diagnose {

ScenarioSensors scenario_sensors(const core::Json& scenario, const std::string& source) {
  ScenarioSensors out;
  out.source = source;
  if (!scenario.is_object()) {
    throw core::InputError("scenario is not a JSON object", source, "give a scenario file");
  }
  const core::Json& protocol = core::require(scenario, "protocol", source);
  const std::string where = source + ": protocol";
  if (protocol.contains("duration_s")) {
    out.duration_s = core::require_number(protocol, "duration_s", where);
  } else if (protocol.contains("phases") && protocol["phases"].is_array()) {
    double total = 0.0;
    for (std::size_t i = 0; i < protocol["phases"].size(); ++i) {
      total += core::require_number(protocol["phases"][i], "duration_s",
                                    where + ".phases[" + std::to_string(i) + "]");
    }
    out.duration_s = total;
  } else {
    throw core::InputError("cannot tell how long the scenario runs", where,
                           "give protocol.duration_s or protocol.phases[].duration_s");
  }
  if (!(out.duration_s > 0.0)) {
    throw core::InputError("scenario duration " + std::to_string(out.duration_s) + " s", where,
                           "the protocol must last longer than 0 s");
  }
  int elements = 30;
  if (scenario.contains("drill") && scenario["drill"].contains("elements")) {
    elements =
        static_cast<int>(core::require_number(scenario["drill"], "elements", source + ": drill"));
  }
  out.sensors = {"bit", "bit_element", "sample", "sample_min", "sample_max", "sample_peak"};
  for (int e = 0; e < elements; ++e) out.sensors.push_back("element_" + std::to_string(e));
  return out;
}

ScenarioSensors read_scenario_sensors(const std::string& path) {
  return scenario_sensors(core::read_json_file(path), path);
}

}  // namespace icedrill::diagnose
