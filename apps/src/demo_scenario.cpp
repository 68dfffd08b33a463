// The demo's reduced scenario. Reference values are those of examples/paper/reference.json.
#include "demo_scenario.h"

namespace icedrill::apps::demo {

DemoSetup demo_setup(bool quick) {
  DemoSetup d;
  d.scenario = core::Json::parse(R"json({
    "schema_version": 1,
    "name": "icedrill demo (reduced reference scenario)",
    "bed": {
      "bucket_diameter_mm": 30, "depth_mm": 24, "seed": 1,
      "zones": [{"outer_radius_mm": 10, "radius_min_mm": 1.2, "radius_max_mm": 1.4},
                {"outer_radius_mm": 15, "radius_min_mm": 1.6, "radius_max_mm": 1.9}],
      "settle": {"gravity_m_s2": 9.81, "ke_per_particle_j": 1e-9, "max_time_s": 1.0}
    },
    "materials": {
      "soil": {"density": 3000, "shear_modulus": 4e6, "poisson_ratio": 0.25, "friction": 0.8,
               "rolling_friction": 0.6, "restitution": 0.25, "thermal_conductivity": 50.5,
               "specific_heat": 600, "initial_temperature_c": -180, "moisture_content": 0.05},
      "drill": {"density": 7850, "shear_modulus": 8e10, "poisson_ratio": 0.25, "friction": 0.5,
                "rolling_friction": 0.1, "restitution": 0.3, "thermal_conductivity": 27.5,
                "specific_heat": 600, "initial_temperature_c": -115}
    },
    "drill": {"geometry": "auger", "outer_diameter_mm": 12, "shaft_diameter_mm": 7,
              "pitch_mm": 6, "length_mm": 50, "elements": 10},
    "protocol": {"rpm": 200, "feed_mm_per_min": 480,
                 "phases": [{"type": "drill", "duration_s": 2},
                            {"type": "dwell", "duration_s": 0.5},
                            {"type": "lift", "height_mm": 20, "speed_mm_per_min": 2400}]},
    "environment": {"preset": "lunar"},
    "heat": {"terms": ["contact_conduction", "drill_conduction", "friction", "drill_axial", "ice"],
             "thermal_dt_s": 0.002, "probe_interval_s": 0.02},
    "output": {"series_interval_s": 0.02, "snapshot_interval_s": 0}
  })json");
  d.response_time_s = 2.0;
  if (quick) {
    auto& ph = d.scenario["protocol"]["phases"];
    ph[0]["duration_s"] = 0.05;
    ph[1]["duration_s"] = 0.02;
    ph[2]["height_mm"] = 0.5;
    d.scenario["bed"]["depth_mm"] = 12;
    d.scenario["protocol"]["feed_mm_per_min"] = 12000;  // 10 mm in 0.05 s: the bit is in the bed
    d.scenario["heat"]["probe_interval_s"] = 0.005;
    d.scenario["heat"]["thermal_dt_s"] = 0.001;
    d.scenario["output"]["series_interval_s"] = 0.005;
    d.response_time_s = 0.05;
  }
  d.factors = core::Json::parse(R"json({
    "schema_version": 1,
    "description": "Seed paper, Table 5 (as examples/paper/factors.json): axial points at coded -2/+2.",
    "alpha": 2,
    "factors": [
      {"name": "Kp", "unit": "W/(m*K)", "axial_low": 1, "axial_high": 100,
       "description": "particle thermal conductivity"},
      {"name": "Cp", "unit": "J/(kg*K)", "axial_low": 200, "axial_high": 1000,
       "description": "particle specific heat"},
      {"name": "Kg", "unit": "W/(m*K)", "axial_low": 5, "axial_high": 50,
       "description": "drill thermal conductivity"},
      {"name": "Cg", "unit": "J/(kg*K)", "axial_low": 400, "axial_high": 800,
       "description": "drill specific heat"}
    ]
  })json");
  d.map = core::Json::parse(R"json({
    "schema_version": 1,
    "description": "the paper's four thermal factors",
    "bindings": {"Kp": "materials.soil.thermal_conductivity", "Cp": "materials.soil.specific_heat",
                 "Kg": "materials.drill.thermal_conductivity", "Cg": "materials.drill.specific_heat"}
  })json");
  d.map["times_s"] = {d.response_time_s};
  const std::string drill_s = quick ? "0.05 s" : "2 s";
  d.reductions = {
      {"particles", "≈ 18,700 spheres (45 mm bucket, 90 mm deep)",
       quick ? "a few hundred (30 mm bucket, 12 mm deep)" : "≈ 1,500 (30 mm bucket, 24 mm deep)",
       "particle count sets the cost per step"},
      {"particle radii", "0.8–1.0 mm near the drill, 1.2–1.5 mm beyond 17.5 mm",
       "1.2–1.4 mm within 10 mm, 1.6–1.9 mm beyond", "fewer, larger spheres; longer stable step"},
      {"soil shear modulus", "4e7 Pa (paper's lower bound; real regolith 3e9 Pa)", "4e6 Pa",
       "the stable step grows with 1/sqrt(G): √10 ≈ 3.2× fewer steps"},
      {"drill", "25 mm auger, 15 mm shaft, 10 mm pitch, 150 mm, 30 elements",
       "12 mm auger, 7 mm shaft, 6 mm pitch, 50 mm, 10 elements", "fits the smaller bucket"},
      {"protocol", "200 rpm, 40 mm/min, 80 s drilling (53 mm), 1 s dwell, 60 mm lift",
       std::string(quick ? "200 rpm, 12000 mm/min, " : "200 rpm, 480 mm/min, ") + drill_s +
           " drilling, then dwell and lift (shortened)",
       "duration sets the number of steps; the feed keeps a useful depth"},
      {"response time", "80 s (end of drilling)", "end of drilling (" + drill_s + ")",
       "the responses are read at the same stage of the protocol"},
      {"heat", "paper's four terms, thermal step 1 ms",
       "the same four terms plus ice sublimation, thermal step " +
           std::string(quick ? "1 ms" : "2 ms"),
       "ice loss for the timeline; a looser thermal step (sub-stepped where unstable)"},
  };
  return d;
}

}  // namespace icedrill::apps::demo
