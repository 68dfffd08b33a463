// Simulated or recorded temperature series keyed by sensor name, and linear interpolation of a
// simulation onto a recording's sample times (the simulation's own step is finer and unrelated).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "icedrill/diagnose/recording.h"

namespace icedrill::diagnose {

struct Series {
  std::vector<double> time_s;
  std::map<std::string, std::vector<double>> sensors_c;
};

// Values of (t, v) at `at`, linear between samples. Times of `at` may lie outside [t.front(),
// t.back()] by at most `tolerance` (then the end value is used); further out is an
// InputError naming `what`.
std::vector<double> interpolate(const std::vector<double>& t, const std::vector<double>& v,
                                const std::vector<double>& at, double tolerance,
                                const std::string& what);

// A series in the recording format (docs/recording.md): e.g. a baseline simulation exported
// to CSV. Phase labels are ignored.
Series series_from_recording(const Recording& recording);

// Every sensor of `recording` taken from `series` and interpolated onto the recording's
// times; InputError when the series lacks a sensor or does not span the recording.
std::map<std::string, std::vector<double>> on_recording_times(const Series& series,
                                                              const Recording& recording,
                                                              const std::string& what);

}  // namespace icedrill::diagnose
