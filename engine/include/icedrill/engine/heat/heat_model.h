// The engine's heat side: a ThermalCoupling that carries L independent temperature fields
// ("lanes") through one mechanical run, built from the scenario's `heat` section with its
// terms (plugins, heat_term.h) and probes, and an energy ledger per lane. docs/heat.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/thermal_coupling.h"

namespace icedrill::engine::heat {

// Row i = particle (or drill element) i, column l = lane l: the lanes of one body are
// contiguous, so one pass over the contacts updates every lane.
using LaneField = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using LaneRow = Eigen::Array<double, 1, Eigen::Dynamic>;

// Filled by the mechanics before it creates the heat model.
struct MechanicalContext {
  double soil_youngs_sim = 0.0, soil_poisson = 0.25;  // moduli the DEM runs with (Pa)
  double drill_youngs = 0.0, drill_poisson = 0.25;
  double mechanical_dt = 0.0;                                  // s
  DrillView drill;                                             // geometry at t = 0
  double bucket_radius = 0.0, floor_z = 0.0, bed_top_z = 0.0;  // m
  std::vector<double> radius, mass;                            // per particle at t = 0
};

// One ledger line: a source (heat generated) or a sink (heat lost), J, cumulative.
struct LedgerLine {
  std::string name;
  bool source = true;
  double joules = 0.0;
};

// One lane's values at the end of the run (or now), SI inside, °C where the name says so.
struct LaneResult {
  std::string name;
  double bit_temperature_c = 0.0;  // the sensor reading (element 0 through the sensor model)
  double bit_element_c = 0.0;      // element 0
  double sample_mean_temperature_c = 0.0, sample_min_temperature_c = 0.0,
         sample_max_temperature_c = 0.0;  // NaN when the region holds no particle
  int sample_particles = 0;
  double sample_peak_temperature_c = 0.0;       // collected sample: highest Lagrangian peak
  double sample_peak_mean_temperature_c = 0.0;  // collected sample: mean of the peaks
  int collected_particles = 0;
  double ice_lost_kg = 0.0;
  double frictional_heat_j = 0.0;    // heat booked from dissipated contact energy
  double drive_work_j = 0.0;         // the drill's mechanical work (torque·ω + force·feed)
  double torque_omega_work_j = 0.0;  // ∫ torque·ω dt alone
  std::vector<double> drill_elements_c;
  std::vector<LedgerLine> ledger;
  double stored_particles_j = 0.0, stored_drill_j = 0.0;  // change since begin()
  double generated_j = 0.0, lost_j = 0.0;
  double energy_balance_relative_error = 0.0;
  int max_split = 1;  // largest number of stable sub-steps one thermal step needed

  // The `--json` form: the keys of issue 5 plus the ledger.
  core::Json to_json() const;
};

// The heat model the mechanics drives. Beyond ThermalCoupling it says how many mechanical
// steps make one thermal step, and exposes results, fields and the HDF5 writer.
class HeatModel : public ThermalCoupling {
 public:
  virtual int substeps() const = 0;
  // Whether any lane's terms use the power dissipated at particle–particle contacts
  // (frictional heating with heat.friction.particle_particle).
  virtual bool needs_contact_power() const = 0;
  virtual int lanes() const = 0;
  virtual std::vector<std::string> lane_names() const = 0;
  virtual std::vector<LaneResult> results() const = 0;
  // Temperatures (K) of particles and drill elements in the mechanics' current order.
  virtual const LaneField& particle_temperatures() const = 0;
  virtual const LaneField& drill_temperatures() const = 0;
  virtual const LaneField& ice_mass() const = 0;  // kg per particle (zeros without ice)
  // Writes /heat (per-lane series, ledger, settings) into an open HDF5 file (hid_t value).
  virtual void write_hdf5(std::int64_t file_id) const = 0;
  // Names of the per-lane particle-temperature fields in snapshots ("temperature_c_<lane>");
  // the driver writes particle_temperatures() under them (°C) and lists them in the XDMF.
  virtual std::vector<std::string> snapshot_fields() const = 0;
  // Checkpoints: the whole thermal state (every lane's fields, the drill elements, probes,
  // series, ledger and the terms' own state) at the end of a thermal step. load() comes
  // after begin(), in a model built from the same scenario; a state of another shape is an
  // InputError.
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
};

// nullptr when the scenario has no heat (no `heat` section or heat.enabled false). Throws
// core::InputError naming `source` and the dotted path of a bad value.
std::unique_ptr<HeatModel> make_heat_model(const core::Json& scenario, const std::string& source,
                                           const MechanicalContext& ctx);

// Checks the scenario's heat section (terms, lanes, parameters, environment) as
// make_heat_model does, without the mechanics: run before the bed is settled, and by
// --dry-run, so that a bad heat value is reported at once. Throws core::InputError.
void validate_heat(const core::Json& scenario, const std::string& source);

// The heat-term names a scenario may write in heat.terms, with a one-line summary each.
std::vector<std::pair<std::string, std::string>> heat_term_names();

}  // namespace icedrill::engine::heat

// The mechanics' driver names these from icedrill::engine (contracts.md).
namespace icedrill::engine {
using heat::HeatModel;
using heat::make_heat_model;
using heat::MechanicalContext;
using heat::validate_heat;
}  // namespace icedrill::engine
