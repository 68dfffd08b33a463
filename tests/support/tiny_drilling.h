// The tiny drilling run that several suites share: about 100 spheres in a 16-mm bucket, an
// 8-mm auger at 300 rpm and 3000 mm/min for 0.02 s, made thermally fast (heat capacities of
// 20 J/(kg K), a drill at +20 °C in soil at −180 °C) so that temperatures move by kelvins.
// Each suite adds its own `heat` and `output` sections.
#pragma once

#include <string>

#include "icedrill/core/json_io.h"

namespace icedrill::testing {

inline core::Json tiny_drilling_doc(const std::string& cache_dir) {
  core::Json d = core::Json::parse(R"({
    "schema_version": 1,
    "bed": {"bucket_diameter_mm": 16, "depth_mm": 6, "seed": 3,
            "zones": [{"outer_radius_mm": 8, "radius_min_mm": 0.9, "radius_max_mm": 1.1}],
            "settle": {"max_time_s": 0.5}},
    "materials": {"soil": {"thermal_conductivity": 100, "specific_heat": 20,
                           "initial_temperature_c": -180},
                  "drill": {"thermal_conductivity": 50, "specific_heat": 20,
                            "initial_temperature_c": 20}},
    "drill": {"outer_diameter_mm": 8, "shaft_diameter_mm": 4, "pitch_mm": 4, "length_mm": 20,
              "bit_height_mm": 2, "elements": 4, "segments_per_turn": 18},
    "protocol": {"rpm": 300, "feed_mm_per_min": 3000,
                 "phases": [{"type": "drill", "duration_s": 0.02}]}
  })");
  d["bed"]["cache_dir"] = cache_dir;
  return d;
}

}  // namespace icedrill::testing
