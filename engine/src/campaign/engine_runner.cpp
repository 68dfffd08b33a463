// The real runner: one DEM run with lanes through run_simulation, the lanes' probe series read
// back from /heat/lanes/<name>/ of the run file (docs/heat.md, "HDF5 layout").
#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/progress.h"
#include "icedrill/engine/campaign/group_runner.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"

namespace icedrill::engine::campaign {
namespace {

std::vector<double> read_vector(hid_t file, const std::string& name, const std::string& path) {
  const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (set < 0) throw core::InternalError(path + ": no dataset " + name);
  const hid_t space = H5Dget_space(set);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> v(std::size_t(n > 0 ? n : 0));
  herr_t st = 0;
  if (n > 0) st = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(set);
  if (st < 0) throw core::InternalError(path + ": cannot read " + name);
  return v;
}

double number_or_nan(const core::Json& j, const char* key) {
  auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<double>()
                                            : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<std::vector<double>> read_lane_series(const std::string& h5_path,
                                                  const std::string& lane,
                                                  const std::vector<std::string>& columns) {
  const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw core::InputError("cannot open run file " + h5_path, "read_lane_series",
                           "give a run.h5 written with heat");
  std::vector<std::vector<double>> out;
  try {
    out.push_back(read_vector(file, "/heat/time_s", h5_path));
    for (const auto& c : columns)
      out.push_back(read_vector(file, "/heat/lanes/" + lane + "/" + c, h5_path));
  } catch (const core::Error& e) {
    H5Fclose(file);
    throw core::InputError(e.what(), h5_path, "check the lane and column names (docs/heat.md)");
  }
  H5Fclose(file);
  return out;
}

GroupResult EngineRunner::run(const GroupSpec& spec) {
  const Scenario sc = parse_scenario(spec.scenario, spec.scenario_source);
  RunOptions opt;
  opt.threads = threads;
  opt.output = spec.h5_path;  // RunFileWriter writes a temporary and renames it on commit
  opt.version = version;
  // A long run writes checkpoints as its scenario asks (output.checkpoint_interval_s, with
  // the heat state); one killed before it finished continues from its last checkpoint when
  // the campaign is resumed, bit for bit (docs/campaign.md, "Resuming").
  opt.checkpoint_path = spec.h5_path + ".checkpoint";
  namespace fs = std::filesystem;
  // Run files left half-written by a killed attempt (<run>.h5.tmp.<pid>.<n>) go first.
  {
    const fs::path h5(spec.h5_path);
    const std::string stale = h5.filename().string() + ".tmp.";
    std::error_code ec;
    for (const auto& e :
         fs::directory_iterator(h5.parent_path().empty() ? "." : h5.parent_path(), ec))
      if (e.path().filename().string().rfind(stale, 0) == 0) fs::remove(e.path(), ec);
  }
  if (fs::exists(opt.checkpoint_path)) {
    opt.restart = opt.checkpoint_path;
    if (log)
      log("campaign: " + fs::path(spec.h5_path).stem().string() + " continues from " +
          fs::path(opt.checkpoint_path).filename().string());
  }
  // Progress of a long run, one line per checkpoint; the rate is taken from the first
  // checkpoint of this invocation on (bed preparation and a restart's loading left out).
  const std::string run_name = fs::path(spec.h5_path).stem().string();
  const auto t0 = std::chrono::steady_clock::now();
  double t_first = -1.0, wall_first = 0.0;
  opt.on_checkpoint = [&](double t, double t_end) {
    if (!log) return;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream o;
    o << "campaign: " << run_name << " at t = " << t << " s of " << t_end << " s";
    if (t_first < 0.0) {
      t_first = t;
      wall_first = wall;
    } else if (t > t_first) {
      const double rate = (t - t_first) / std::max(wall - wall_first, 1e-9);
      o << ", ETA " << core::format_duration((t_end - t) / rate);
    }
    log(o.str());
  };
  RunSummary s;
  try {
    s = run_simulation(sc, opt);
  } catch (const core::InputError& e) {
    if (opt.restart.empty()) throw;
    // A checkpoint this run cannot continue from (another scenario's, cut short, written over
    // another settled bed): start over, and say so — it can cost hours.
    if (log)
      log("campaign: " + run_name + " cannot continue from " +
          fs::path(opt.checkpoint_path).filename().string() + " (" + e.what() +
          "); it starts again from t = 0");
    fs::remove(opt.checkpoint_path);
    opt.restart.clear();
    s = run_simulation(sc, opt);
  }
  std::error_code gone;
  fs::remove(opt.checkpoint_path, gone);
  if (!s.heat || !s.heat_summary.is_array())
    throw core::InternalError(spec.h5_path + ": the run carried no heat lanes");
  GroupResult r;
  r.mean_torque_nm = s.mean_torque;
  r.wall_time_s = s.wall_time;
  const hid_t file = H5Fopen(spec.h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw core::InternalError("cannot open " + spec.h5_path + " after the run");
  try {
    const std::vector<double> time = read_vector(file, "/heat/time_s", spec.h5_path);
    for (const auto& name : spec.lane_names) {
      LaneSeries l;
      l.name = name;
      l.time_s = time;
      // Lane names are L000.. (letters and digits), so the group name is the lane name.
      l.bit_c = read_vector(file, "/heat/lanes/" + name + "/bit_sensor_c", spec.h5_path);
      l.sample_c = read_vector(file, "/heat/lanes/" + name + "/sample_mean_c", spec.h5_path);
      bool found = false;
      for (const auto& lj : s.heat_summary) {
        if (lj.value("name", std::string()) != name) continue;
        l.sample_peak_c = number_or_nan(lj, "sample_peak_temperature_c");
        l.ice_lost_kg = number_or_nan(lj, "ice_lost_kg");
        l.frictional_heat_j = number_or_nan(lj, "frictional_heat_j");
        l.drive_work_j = number_or_nan(lj, "drive_work_j");
        l.torque_omega_work_j = number_or_nan(lj, "torque_omega_work_j");
        found = true;
      }
      if (!found) throw core::InternalError(spec.h5_path + ": no results for lane " + name);
      r.lanes.push_back(std::move(l));
    }
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  return r;
}

}  // namespace icedrill::engine::campaign
