// Reading the heat side's per-lane series from an `icedrill simulate` run file (/heat in
// run.h5, docs/heat.md "HDF5 layout") as diagnose Series with the recording's sensor names,
// and exporting them in the recording format (for a --baseline CSV or synthetic recordings).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "icedrill/diagnose/series.h"

namespace icedrill::diagnose {

// Every lane of the run file: (lane name, series of bit, bit_element, sample, sample_min,
// sample_max, sample_peak, element_<k>). InputError when the file cannot be read or has no
// /heat group.
std::vector<std::pair<std::string, Series>> read_run_heat_series(const std::string& path);

// The series as recording CSV text (time_s, <sensor>_c ...); sensors with a non-finite value
// anywhere (e.g. an empty sample region) are left out.
std::string series_to_csv(const Series& series);

}  // namespace icedrill::diagnose
