// The embedded default of `icedrill demo`: a reduced drilling scenario (every reduction from
// examples/paper/reference.json listed, for the report), the paper's four thermal factors and
// the map that binds them.
#pragma once

#include <string>
#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::apps::demo {

struct Reduction {
  std::string what, reference, demo, why;
};

struct DemoSetup {
  core::Json scenario, factors, map;
  double response_time_s = 0.0;  // end of drilling
  std::vector<Reduction> reductions;
};

// quick: a much shorter run for tests (drilling 0.05 s); the report says so.
DemoSetup demo_setup(bool quick);

}  // namespace icedrill::apps::demo
