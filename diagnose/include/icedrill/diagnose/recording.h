// A test-rig recording: time in seconds, one or more thermocouple channels in °C named in the
// header, optionally a phase label per row (docs/recording.md). Reading validates everything a
// diagnosis relies on, so that later stages can assume a clean, uniformly sampled series.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "icedrill/core/csv.h"

namespace icedrill::diagnose {

// One sensor channel: `name` is the sensor (e.g. "bit"), `column` the header cell it came from.
struct SensorSeries {
  std::string name;
  std::string column;
  std::vector<double> values_c;
};

// A contiguous run of rows carrying the same phase label: rows [first, last].
struct PhaseSpan {
  std::string name;
  std::size_t first = 0;
  std::size_t last = 0;
};

struct Recording {
  std::string source;
  std::vector<double> time_s;
  std::vector<SensorSeries> sensors;
  std::vector<std::string> phase;  // one label per row, empty when there is no phase column

  std::size_t size() const { return time_s.size(); }
  double start() const { return time_s.front(); }
  double end() const { return time_s.back(); }
  double median_step() const;
  const SensorSeries* find(std::string_view sensor) const;
  // Contiguous phase runs; one span named "all" when the recording has no phase column.
  std::vector<PhaseSpan> phase_spans() const;
};

// Limits the reader enforces; the defaults are documented in docs/recording.md.
struct RecordingOptions {
  std::size_t min_rows = 3;
  // Largest allowed deviation of any time step from the median step, as a fraction of it:
  // the noise model treats samples as equally spaced, and loggers jitter by a few percent.
  double max_step_jitter = 0.10;
};

// What a column header means under the recording's header convention.
struct ColumnKind {
  enum Kind { kTime, kPhase, kSensor } kind = kSensor;
  std::string sensor;  // for kSensor
};
// Interprets one header cell; InputError (naming `source`) for units that are not °C, a
// missing unit or a malformed sensor name.
ColumnKind classify_column(const std::string& header, const std::string& source);

Recording parse_recording(const core::CsvTable& table, const RecordingOptions& options = {});
Recording read_recording(const std::string& path, const RecordingOptions& options = {});

// Serialises a recording in the canonical header convention (`time_s`, `<sensor>_c`, `phase`).
std::string to_csv(const Recording& recording);

// What a diagnosis needs to know about the scenario that a recording is compared with.
struct ScenarioSensors {
  std::string source;
  double duration_s = 0.0;
  std::vector<std::string> sensors;  // every sensor name the simulation can produce
};

// InputError when the recording runs past the scenario's duration (by more than half a sample)
// or names a sensor that the scenario does not have.
void check_against_scenario(const Recording& recording, const ScenarioSensors& scenario);

}  // namespace icedrill::diagnose
