// The plugin interface of the heat side: a heat term adds the energy of one physical
// mechanism to the lanes' bodies over a (sub-)step and books it in the ledger. Each term is
// one class in src/heat/terms/<name>.cpp; term_registry.cpp lists them by the names users
// write in heat.terms (one line each).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/heat/heat_model.h"
#include "icedrill/engine/heat/properties.h"
#include "icedrill/engine/thermal_coupling.h"

namespace icedrill::engine::heat {

struct SoilSettings {
  double conductivity = 50.5;    // W/(m·K), the contact (effective) conductivity
  double specific_heat = 600.0;  // J/(kg·K)
  double initial_k = 93.15;
  double moisture = 0.05;  // ice mass fraction of a particle
  double emissivity = 0.4;
  SpecificHeat cp;
  Conductivity k;
};

struct DrillSettings {
  double conductivity = 27.5, specific_heat = 600.0, initial_k = 158.15, emissivity = 0.4;
  SpecificHeat cp;
  Conductivity k;
};

struct EnvironmentSettings {
  std::string preset = "lunar";
  double radiative_k = 33.15;  // surroundings seen by exposed surfaces
  double gas_k = 77.15;
  double convection = 0.0;  // W/(m²·K)
  double pressure = 0.0;    // Pa
};

// Particles whose centre lies in the box start at the region's temperature (later regions
// win); the rest at materials.soil.initial_temperature_c.
struct InitialRegion {
  double box[6] = {0, 0, 0, 0, 0, 0};  // x0, x1, y0, y1, z0, z1 in m
  double temperature_k = 0.0;
};

// One lane: its name, its own copy of the scenario with the lane's `set` applied, and the
// thermal settings parsed from it.
struct LaneSettings {
  std::string name;
  std::string where;  // "<file>: heat.lanes[2] (\"axial\")" or "<file>"
  core::Json doc;
  std::vector<std::string> terms;
  SoilSettings soil;
  DrillSettings drill;
  EnvironmentSettings env;
  std::vector<InitialRegion> regions;
  bool has_term(std::string_view t) const;
};

// Geometry shared by every lane (mechanical, fixed at creation).
struct BodyGeometry {
  MechanicalContext mech;
  double soil_density = 3000.0, drill_density = 7850.0;
  int elements = 30;
  double element_length = 0.005;
  std::vector<double> element_mass, element_area, element_surface;  // kg, m², m²
};

// Cumulative energy per lane of every ledger line.
class Ledger {
 public:
  enum class Kind { kSource, kSink, kInfo };  // info lines are exchanges, not in the balance
  explicit Ledger(int lanes = 1) : lanes_(lanes) {}
  int add(std::string name, Kind kind);
  void book(int id, const LaneRow& joules) { values_[static_cast<std::size_t>(id)] += joules; }
  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int id) const { return names_[static_cast<std::size_t>(id)]; }
  Kind kind(int id) const { return kinds_[static_cast<std::size_t>(id)]; }
  const LaneRow& value(int id) const { return values_[static_cast<std::size_t>(id)]; }
  LaneRow total(Kind kind) const;
  // The cumulative values, line by line (checkpoints).
  const std::vector<LaneRow>& rows() const { return values_; }
  void set_rows(std::vector<LaneRow> rows) { values_ = std::move(rows); }

 private:
  int lanes_;
  std::vector<std::string> names_;
  std::vector<Kind> kinds_;
  std::vector<LaneRow> values_;
};

// All lanes' thermal state. Particles: N×L; drill elements: E×L.
struct ThermalState {
  int n = 0, lanes = 0, elements = 0;
  std::vector<double> mass, radius;  // particle, in the mechanics' current order
  LaneField energy, temperature, capacity, conductivity, specific_heat, ice;  // particles
  LaneField drill_energy, drill_temperature, drill_capacity, drill_conductivity,
      drill_specific_heat;
  LaneRow dry_fraction;                    // 1 − moisture in lanes with ice, 1 otherwise
  LaneRow ice_lost;                        // kg, cumulative
  LaneRow sensor;                          // bit sensor reading, K
  std::vector<double> exposed_area;        // per particle, m² (bed top surface)
  std::vector<double> drill_exposed_area;  // per element, m² (above the bed surface)
};

// What a term sees during one (sub-)step. dt_sub is per lane: a lane that needs fewer
// stable sub-steps than another is idle (dt_sub 0) in the extra ones, so that each lane
// computes exactly what it would compute alone.
struct StepContext {
  const ThermalStepInput& in;
  const ParticleView& particles;
  const DrillView& drill;
  const ThermalState& state;
  LaneField& d_energy;        // J into each particle over this sub-step
  LaneField& d_drill_energy;  // J into each drill element
  LaneField& d_ice;           // kg of ice added to each particle (negative: sublimated)
  double t0 = 0.0, dt = 0.0;  // the thermal step
  LaneRow& sub_t0;            // start of this sub-step, per lane (rows owned by the model)
  LaneRow& dt_sub;            // per lane
  LaneRow& fraction;          // dt_sub / dt: the share of the step's integrals
  Ledger& ledger;
};

class HeatTerm {
 public:
  virtual ~HeatTerm() = default;
  // Adds, per lane, an upper bound of max over bodies of (Σ conductance / heat capacity) that
  // this term contributes (1/s). The stable sub-step is safety / (Σ of all terms' rates).
  virtual void add_rate(const StepContext& /*ctx*/, LaneRow& /*rate*/) {}
  // Adds this term's energy over ctx.dt_sub to ctx.d_energy / d_drill_energy and books it.
  virtual void apply(StepContext& ctx) = 0;
  // After the whole thermal step (the sensor model).
  virtual void end_step(const StepContext& /*ctx*/, ThermalState& /*state*/) {}
  // Whether the model must compute exposed areas for this term.
  virtual bool needs_exposure() const { return false; }
  // Whether this term turns the power dissipated at particle–particle contacts into heat
  // (the mechanics then books it per pair and channel; drill contacts always book theirs).
  virtual bool needs_contact_power() const { return false; }
  // What a term carries from one thermal step to the next, for checkpoints (most terms
  // carry nothing: their members are settings and per-step scratch).
  virtual void save_state(std::ostream& /*out*/) const {}
  virtual void load_state(std::istream& /*in*/) {}
};

// What a term's factory gets: every lane's settings (with the term's own parameter object
// at heat.<name>), which lanes enable it, the geometry and the ledger to register lines in.
struct TermSetup {
  std::string name;
  const std::vector<LaneSettings>& lanes;
  const BodyGeometry& geom;
  Ledger& ledger;
  LaneRow on;  // 1 where the lane enables the term, else 0

  int lane_count() const { return static_cast<int>(lanes.size()); }
  const core::Json* params(int lane) const;  // nullptr when absent
  std::string where(int lane) const;         // "<file>: heat.lanes[..]: heat.<name>"
  // InputError naming the first unknown key of heat.<name> in any lane.
  void check_keys(std::initializer_list<std::string_view> allowed) const;
  // Per-lane number from heat.<name>.<key> (default when absent), range-checked.
  LaneRow number(const std::string& key, double fallback, double lo, double hi) const;
  std::vector<std::string> text(const std::string& key, const std::string& fallback,
                                std::initializer_list<std::string_view> allowed) const;
  LaneRow flag(const std::string& key, bool fallback) const;
  // heat.<name>.elements: how many drill elements from the bit take a bit heat source (1 by
  // default, at most all), the same in every lane (InputError otherwise).
  int bit_elements() const;
};

// Adds `heat` (J per lane) to the first `elements` drill elements, shared equally.
inline void add_to_bit(StepContext& ctx, const LaneRow& heat, int elements) {
  const double share = 1.0 / elements;
  for (int e = 0; e < elements; ++e) ctx.d_drill_energy.row(e) += heat * share;
}

using TermFactory = std::unique_ptr<HeatTerm> (*)(const TermSetup&);

struct TermInfo {
  std::string_view name;
  TermFactory make;
  bool paper_default;  // part of the paper's model, on when heat.terms is not given
  std::string_view summary;
};

const std::vector<TermInfo>& term_registry();
const TermInfo* find_term(std::string_view name);

// Used inside each term's file: `std::unique_ptr<HeatTerm> make_<name>(const TermSetup&);`
#define ICEDRILL_HEAT_TERM_FACTORY(name) \
  std::unique_ptr<HeatTerm> make_##name(const TermSetup& setup)

}  // namespace icedrill::engine::heat
