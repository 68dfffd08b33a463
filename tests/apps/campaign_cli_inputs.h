// The inputs both `icedrill campaign` CLI suites (one process and mpirun) run: the tiny
// drilling scenario of tests/support/tiny_drilling.h with heat capacities of 5 J/(kg K), a
// map binding K_p, C_g and rpm, and a design of two rpm levels with two thermal settings each
// plus the centre (three mechanical runs).
#pragma once

#include <filesystem>

#include "icedrill/core/json_io.h"
#include "support/tiny_drilling.h"

namespace icedrill::testing {

inline core::Json campaign_tiny_scenario(const std::filesystem::path& cache) {
  core::Json d = tiny_drilling_doc(cache.string());
  d["materials"]["soil"]["specific_heat"] = 5;
  d["materials"]["drill"]["specific_heat"] = 5;
  d["heat"] = core::Json::parse(R"({
    "terms": ["contact_conduction", "drill_conduction", "friction", "drill_axial"],
    "probe_interval_s": 0.001})");
  d["output"] = core::Json::parse(R"({"series_interval_s": 0.001, "snapshot_interval_s": 0})");
  return d;
}

inline const char* const kCampaignMap = R"({"schema_version": 1,
  "bindings": {"Kp": "materials.soil.thermal_conductivity",
               "Cg": "materials.drill.specific_heat", "rpm": "protocol.rpm"},
  "times_s": [0.01, 0.02]})";

inline const char* const kCampaignDesign =
    "std_order,run_order,block,point_type,Kp,Cg,rpm\n"
    "1,1,1,factorial,50,3,200\n"
    "2,2,1,factorial,150,8,200\n"
    "3,3,1,factorial,50,8,400\n"
    "4,4,1,factorial,150,3,400\n"
    "5,5,1,center,100,5,300\n";

}  // namespace icedrill::testing
