#include "icedrill/diagnose/recording.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/units.h"

namespace icedrill::diagnose {
namespace {

using core::InputError;

bool valid_sensor_name(std::string_view s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Units written inside brackets that mean degrees Celsius.
bool is_celsius_unit(const std::string& unit) {
  const std::string u = lower(unit);
  return u == "degc" ||
         u == "\xc2\xb0"
              "c" ||
         u == "c" || u == "celsius" || u == "deg c";
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

double Recording::median_step() const {
  if (time_s.size() < 2) return 0.0;
  std::vector<double> d(time_s.size() - 1);
  for (std::size_t i = 1; i < time_s.size(); ++i) d[i - 1] = time_s[i] - time_s[i - 1];
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

const SensorSeries* Recording::find(std::string_view sensor) const {
  for (const auto& s : sensors) {
    if (s.name == sensor) return &s;
  }
  return nullptr;
}

std::vector<PhaseSpan> Recording::phase_spans() const {
  std::vector<PhaseSpan> spans;
  if (time_s.empty()) return spans;
  if (phase.empty()) return {PhaseSpan{"all", 0, time_s.size() - 1}};
  for (std::size_t i = 0; i < phase.size(); ++i) {
    if (spans.empty() || spans.back().name != phase[i]) {
      spans.push_back(PhaseSpan{phase[i], i, i});
    } else {
      spans.back().last = i;
    }
  }
  return spans;
}

ColumnKind classify_column(const std::string& header, const std::string& source) {
  const std::string h = core::trim(header);
  const std::string where = source + ": header column '" + h + "'";
  const std::string todo =
      "name sensor columns '<sensor>_c' or '<sensor> [degC]' with temperatures in degrees "
      "Celsius (see docs/recording.md)";
  if (h == "time_s" || h == "time [s]") return {ColumnKind::kTime, ""};
  if (h == "phase") return {ColumnKind::kPhase, ""};
  if (lower(h).rfind("time", 0) == 0) {
    throw InputError("time column '" + h + "' is not in seconds", where,
                     "name it 'time_s' and give the time in s");
  }
  std::string name, unit;
  const auto open = h.find('[');
  if (open != std::string::npos) {
    const auto close = h.find(']', open);
    if (close == std::string::npos || close + 1 != h.size()) {
      throw InputError("malformed unit in column '" + h + "'", where, todo);
    }
    name = core::trim(h.substr(0, open));
    unit = core::trim(h.substr(open + 1, close - open - 1));
    if (!is_celsius_unit(unit)) {
      throw InputError("unit '" + unit + "' of column '" + h + "' is not degrees Celsius", where,
                       "convert the temperatures to degC (K - 273.15) and name the column '" +
                           name + " [degC]' or '" + name + "_c'");
    }
  } else {
    const auto us = h.rfind('_');
    if (us == std::string::npos || us == 0) {
      throw InputError("column '" + h + "' carries no unit", where, todo);
    }
    name = h.substr(0, us);
    unit = lower(h.substr(us + 1));
    if (unit != "c") {
      static const char* kOtherUnits[] = {"k", "f", "degf", "degk", "r", "mv", "v"};
      const bool known_other =
          std::find(std::begin(kOtherUnits), std::end(kOtherUnits), unit) != std::end(kOtherUnits);
      if (known_other) {
        throw InputError("unit '" + unit + "' of column '" + h + "' is not degrees Celsius", where,
                         "convert the temperatures to degC and name the column '" + name + "_c'");
      }
      throw InputError("column '" + h + "' carries no unit", where, todo);
    }
  }
  if (!valid_sensor_name(name)) {
    throw InputError("sensor name '" + name + "' in column '" + h + "' is not valid", where,
                     "use letters, digits and '_' starting with a letter (e.g. bit, sample)");
  }
  return {ColumnKind::kSensor, name};
}

Recording parse_recording(const core::CsvTable& table, const RecordingOptions& options) {
  Recording rec;
  rec.source = table.source;
  std::optional<std::size_t> time_col, phase_col;
  std::vector<std::pair<std::size_t, std::string>> sensor_cols;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const ColumnKind kind = classify_column(table.header[c], table.source);
    const std::string where = table.source + ": header";
    if (kind.kind == ColumnKind::kTime) {
      if (time_col) throw InputError("two time columns", where, "keep one 'time_s' column");
      time_col = c;
    } else if (kind.kind == ColumnKind::kPhase) {
      if (phase_col) throw InputError("two phase columns", where, "keep one 'phase' column");
      phase_col = c;
    } else {
      for (const auto& [other, name] : sensor_cols) {
        if (name == kind.sensor) {
          throw InputError("sensor '" + name + "' appears twice (columns '" + table.header[other] +
                               "' and '" + table.header[c] + "')",
                           where, "give each sensor one column");
        }
      }
      sensor_cols.emplace_back(c, kind.sensor);
    }
  }
  if (!time_col) {
    throw InputError("no time column", table.source + ": header",
                     "add a column 'time_s' with the time in seconds");
  }
  if (sensor_cols.empty()) {
    throw InputError("no sensor column", table.source + ": header",
                     "add at least one column '<sensor>_c' (e.g. bit_c) in degC");
  }
  if (table.rows.size() < options.min_rows) {
    throw InputError("recording has " + std::to_string(table.rows.size()) + " rows", table.source,
                     "give at least " + std::to_string(options.min_rows) + " rows");
  }
  const std::size_t n = table.rows.size();
  rec.time_s.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    rec.time_s[r] = table.number(r, *time_col);
    if (r > 0 && !(rec.time_s[r] > rec.time_s[r - 1])) {
      const bool dup = rec.time_s[r] == rec.time_s[r - 1];
      throw InputError(std::string(dup ? "duplicate" : "non-monotonic") + " time " +
                           fmt(rec.time_s[r]) + " s after " + fmt(rec.time_s[r - 1]) + " s",
                       table.where(r), "times must increase strictly from row to row");
    }
  }
  for (const auto& [c, name] : sensor_cols) {
    SensorSeries s;
    s.name = name;
    s.column = table.header[c];
    s.values_c.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      s.values_c[r] = table.number(r, c);
      if (s.values_c[r] < -core::units::kZeroCelsius) {
        throw InputError("temperature " + fmt(s.values_c[r]) + " in column '" + s.column +
                             "' is below absolute zero",
                         table.where(r), "give temperatures in degC");
      }
    }
    rec.sensors.push_back(std::move(s));
  }
  if (phase_col) {
    rec.phase.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      rec.phase[r] = core::trim(table.rows[r][*phase_col]);
      if (rec.phase[r].empty()) {
        throw InputError("empty phase label", table.where(r),
                         "label every row (e.g. drill, dwell, lift) or drop the phase column");
      }
    }
  }
  const double step = rec.median_step();
  for (std::size_t r = 1; r < n; ++r) {
    const double d = rec.time_s[r] - rec.time_s[r - 1];
    if (std::abs(d - step) > options.max_step_jitter * step) {
      throw InputError("time step " + fmt(d) + " s deviates from the median step " + fmt(step) +
                           " s by more than " + fmt(100 * options.max_step_jitter) + " %",
                       table.where(r),
                       "resample the recording to a uniform step (gaps are not supported)");
    }
  }
  return rec;
}

Recording read_recording(const std::string& path, const RecordingOptions& options) {
  return parse_recording(core::read_csv(path), options);
}

std::string to_csv(const Recording& recording) {
  core::CsvTable t;
  t.header.push_back("time_s");
  for (const auto& s : recording.sensors) t.header.push_back(s.name + "_c");
  if (!recording.phase.empty()) t.header.push_back("phase");
  for (std::size_t r = 0; r < recording.size(); ++r) {
    std::vector<std::string> row;
    row.push_back(fmt(recording.time_s[r]));
    for (const auto& s : recording.sensors) row.push_back(fmt(s.values_c[r]));
    if (!recording.phase.empty()) row.push_back(recording.phase[r]);
    t.rows.push_back(std::move(row));
  }
  return core::to_csv(t);
}

void check_against_scenario(const Recording& recording, const ScenarioSensors& scenario) {
  const double half_step = 0.5 * recording.median_step();
  if (recording.end() > scenario.duration_s + half_step) {
    throw InputError("recording " + recording.source + " runs to " + fmt(recording.end()) +
                         " s, longer than the scenario's " + fmt(scenario.duration_s) + " s",
                     scenario.source,
                     "cut the recording at the scenario's end or lengthen the protocol");
  }
  if (recording.start() < -half_step) {
    throw InputError("recording " + recording.source + " starts at " + fmt(recording.start()) +
                         " s, before the simulation's t = 0",
                     recording.source,
                     "shift the times so that t = 0 is when the bit touches the surface");
  }
  for (const auto& s : recording.sensors) {
    if (std::find(scenario.sensors.begin(), scenario.sensors.end(), s.name) ==
        scenario.sensors.end()) {
      std::string names;
      for (const auto& n : scenario.sensors) names += (names.empty() ? "" : ", ") + n;
      throw InputError("sensor '" + s.name + "' (column '" + s.column + "') of " +
                           recording.source + " is not produced by the scenario",
                       scenario.source + " (sensors: " + names + ")",
                       "rename the column to one of the scenario's sensors or drop it");
    }
  }
}

}  // namespace icedrill::diagnose
