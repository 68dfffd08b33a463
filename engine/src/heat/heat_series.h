// The heat probes' time series as recorded in memory and written to /heat in run.h5.
#pragma once

#include <string>
#include <vector>

namespace icedrill::engine::heat {

// Time series of every lane: value[column][record · lanes + lane]; drill[record][element][lane].
struct SeriesStore {
  int lanes = 1, elements = 30;
  std::vector<std::string> lane_names;
  std::vector<double> time;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;
  std::vector<double> drill;  // °C
};

}  // namespace icedrill::engine::heat
