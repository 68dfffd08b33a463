// What the campaign asks of a simulator: run one mechanical scenario that carries several
// thermal lanes and hand back each lane's probe series. EngineRunner is the real DEM engine;
// tests may substitute a double, so the campaign logic is testable without the engine.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::engine::campaign {

struct GroupSpec {
  int id = 0;           // mechanical run number (0-based)
  core::Json scenario;  // the whole scenario, heat.lanes filled in
  std::vector<std::string> lane_names;
  std::string scenario_source;  // original file (relative paths, messages)
  std::string h5_path;          // the run file the runner writes (final name; atomically)
};

struct LaneSeries {
  std::string name;
  std::vector<double> time_s, bit_c, sample_c;  // probe series (°C)
  double sample_peak_c = 0.0;                   // collected-sample peak at the end
  double ice_lost_kg = 0.0;                     // at the end
  // Energies of the whole run [J]: heat booked from dissipated contact energy, the drill's
  // mechanical work, and ∫ torque·ω dt alone (NaN where a journal predates them).
  double frictional_heat_j = 0.0, drive_work_j = 0.0, torque_omega_work_j = 0.0;
};

struct GroupResult {
  std::vector<LaneSeries> lanes;  // in the order of GroupSpec::lane_names
  double mean_torque_nm = 0.0;
  double wall_time_s = 0.0;
};

class GroupRunner {
 public:
  virtual ~GroupRunner() = default;
  virtual GroupResult run(const GroupSpec& spec) = 0;
};

// The DEM engine with heat: run_simulation, then the lanes' series read back from /heat of
// the run file. The run file is written under a temporary name and renamed when complete.
// A run writes checkpoints as its scenario asks (output.checkpoint_interval_s); if a
// checkpoint of an unfinished run is found (the campaign was killed), the run continues from
// it, bit for bit, and `log` (when set) says so.
class EngineRunner : public GroupRunner {
 public:
  int threads = 1;
  std::string version = "0.0.0";
  std::function<void(const std::string&)> log;
  GroupResult run(const GroupSpec& spec) override;
};

// Columns of one lane's probe series from a run file's /heat/lanes/<lane>/ (e.g.
// "bit_sensor_c", "sample_mean_c", "ice_lost_kg"; docs/heat.md); element 0 is /heat/time_s.
// InputError naming the file when it cannot be read or lacks the lane or a column.
std::vector<std::vector<double>> read_lane_series(const std::string& h5_path,
                                                  const std::string& lane,
                                                  const std::vector<std::string>& columns);

}  // namespace icedrill::engine::campaign
