#include "icedrill/diagnose/series.h"

#include <algorithm>
#include <sstream>

#include "icedrill/core/error.h"

namespace icedrill::diagnose {

std::vector<double> interpolate(const std::vector<double>& t, const std::vector<double>& v,
                                const std::vector<double>& at, double tolerance,
                                const std::string& what) {
  if (t.empty() || t.size() != v.size()) {
    throw core::InternalError("interpolate: " + what + " has no samples or mismatched sizes");
  }
  std::vector<double> out(at.size());
  for (std::size_t i = 0; i < at.size(); ++i) {
    const double x = at[i];
    if (x < t.front() - tolerance || x > t.back() + tolerance) {
      std::ostringstream s;
      s << what << " covers " << t.front() << " to " << t.back() << " s but is needed at " << x
        << " s";
      throw core::InputError(s.str(), what,
                             "simulate at least as long as the recording (recording longer "
                             "than the simulation)");
    }
    if (x <= t.front()) {
      out[i] = v.front();
    } else if (x >= t.back()) {
      out[i] = v.back();
    } else {
      const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
      const std::size_t lo = hi - 1;
      const double w = (x - t[lo]) / (t[hi] - t[lo]);
      out[i] = (1.0 - w) * v[lo] + w * v[hi];
    }
  }
  return out;
}

Series series_from_recording(const Recording& recording) {
  Series s;
  s.time_s = recording.time_s;
  for (const auto& sensor : recording.sensors) s.sensors_c[sensor.name] = sensor.values_c;
  return s;
}

std::map<std::string, std::vector<double>> on_recording_times(const Series& series,
                                                              const Recording& recording,
                                                              const std::string& what) {
  std::map<std::string, std::vector<double>> out;
  const double tol = 0.5 * recording.median_step();
  for (const auto& sensor : recording.sensors) {
    auto it = series.sensors_c.find(sensor.name);
    if (it == series.sensors_c.end()) {
      std::string names;
      for (const auto& [n, v] : series.sensors_c) names += (names.empty() ? "" : ", ") + n;
      throw core::InputError(
          "sensor '" + sensor.name + "' of " + recording.source + " is missing from " + what,
          what + " (sensors: " + names + ")", "compare only sensors that the simulation produces");
    }
    out[sensor.name] = interpolate(series.time_s, it->second, recording.time_s, tol,
                                   what + " sensor " + sensor.name);
  }
  return out;
}

}  // namespace icedrill::diagnose
