// Particle ice. A lane with this term gives each particle an ice mass w·m from
// materials.soil.moisture_content w (the rest, (1 − w)·m, is regolith with the soil's c_p);
// the ice adds its own heat capacity (properties.h) and sublimates by Hertz–Knudsen into
// vacuum with the Murphy–Koop vapour pressure (water_ice.h). The sink books the latent heat
// plus the ice enthalpy the vapour carries away, so the stored enthalpy stays consistent.
#include <algorithm>
#include <numbers>

#include "../heat_term.h"
#include "icedrill/engine/heat/water_ice.h"

namespace icedrill::engine::heat {
namespace {

constexpr double kIceDensity = 920.0;  // kg/m³ near 100–200 K

class Ice final : public HeatTerm {
 public:
  explicit Ice(const TermSetup& s)
      : line_(s.ledger.add("sublimation", Ledger::Kind::kSink)),
        latent_line_(s.ledger.add("sublimation_latent", Ledger::Kind::kInfo)) {
    s.check_keys({"alpha", "surfaces", "surface_fraction"});
    alpha_ = s.number("alpha", 1.0, 1e-9, 1.0);
    const auto surfaces = s.text("surfaces", "exposed", {"exposed", "all"});
    const LaneRow frac = s.number("surface_fraction", -1.0, -1.0, 1.0);
    const int L = s.lane_count();
    on_ = s.on;
    all_.resize(L);
    fraction_.resize(L);
    for (int l = 0; l < L; ++l) {
      all_(l) = surfaces[static_cast<std::size_t>(l)] == "all" ? 1.0 : 0.0;
      const double w = s.lanes[static_cast<std::size_t>(l)].soil.moisture;
      // −1: the ice's share of the particle volume, w ρ_p / ρ_ice (capped at 1).
      fraction_(l) =
          frac(l) >= 0.0 ? frac(l) : std::min(1.0, w * s.geom.soil_density / kIceDensity);
      exposure_ = exposure_ || (all_(l) == 0.0 && on_(l) > 0.0);
    }
    acc_.resize(L);
    latent_.resize(L);
  }
  bool needs_exposure() const override { return exposure_; }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    acc_.setZero();
    latent_.setZero();
    for (int i = 0; i < st.n; ++i) {
      const double r = st.radius[static_cast<std::size_t>(i)];
      const double whole = 4.0 * std::numbers::pi * r * r;
      const double exposed =
          st.exposed_area.empty() ? 0.0 : st.exposed_area[static_cast<std::size_t>(i)];
      for (int l = 0; l < st.lanes; ++l) {
        if (on_(l) == 0.0 || ctx.dt_sub(l) == 0.0) continue;
        const double ice = st.ice(i, l);
        if (!(ice > 0.0)) continue;
        const double area = (all_(l) > 0.0 ? whole : exposed) * fraction_(l);
        if (!(area > 0.0)) continue;
        const double t = st.temperature(i, l);
        const double dm =
            std::min(ice, ice::hertz_knudsen_flux(t, alpha_(l)) * area * ctx.dt_sub(l));
        const double latent = dm * ice::latent_heat_j_per_kg(t);
        const double heat = latent + dm * ice_enthalpy(t);
        ctx.d_ice(i, l) -= dm;
        ctx.d_energy(i, l) -= heat;
        acc_(l) += heat;
        latent_(l) += latent;
      }
    }
    ctx.ledger.book(line_, acc_);
    ctx.ledger.book(latent_line_, latent_);
  }

 private:
  int line_, latent_line_;
  bool exposure_ = false;
  LaneRow on_, alpha_, all_, fraction_, acc_, latent_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(ice) {
  return std::make_unique<Ice>(setup);
}

}  // namespace icedrill::engine::heat
