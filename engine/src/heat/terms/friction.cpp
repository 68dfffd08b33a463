// Frictional heating: the mechanical energy the contact law dissipates at drill–particle
// contacts (sliding, viscous damping, rolling resistance: the mechanics integrates all of it)
// becomes heat at the contact, split between drill and particle by thermal effusivity
// e = sqrt(k ρ c): the drill takes β = e_d / (e_d + e_p) (PHYSICS.md §2). Optionally the
// energy dissipated at particle–particle contacts heats both particles equally.
// `drift_per_s` r scales the heat by max(0, 1 + r t) at the sub-step's midpoint t: the heat
// side of a friction coefficient that drifts through the run (wear, a changing surface),
// μ(t)/μ₀ = 1 + r t, while the mechanics keep μ₀. The diagnosis's library has no drift: the
// concealed benchmark hides it as an effect outside the library (docs/diagnose.md).
#include <algorithm>
#include <cmath>

#include "../heat_term.h"

namespace icedrill::engine::heat {
namespace {

class Friction final : public HeatTerm {
 public:
  explicit Friction(const TermSetup& s)
      : drill_line_(s.ledger.add("friction_drill_contacts", Ledger::Kind::kSource)),
        to_drill_line_(s.ledger.add("friction_to_drill", Ledger::Kind::kInfo)),
        pp_line_(s.ledger.add("friction_particle_contacts", Ledger::Kind::kSource)) {
    s.check_keys({"partition", "drill_fraction", "particle_particle", "drift_per_s"});
    const auto partition = s.text("partition", "effusivity", {"effusivity", "fixed"});
    const LaneRow fraction = s.number("drill_fraction", 0.5, 0.0, 1.0);
    const LaneRow pp = s.flag("particle_particle", false);
    drift_ = s.number("drift_per_s", 0.0, -1e3, 1e3);
    const int L = s.lane_count();
    on_ = s.on;
    pp_on_ = s.on * pp;
    fixed_.resize(L);
    fixed_beta_ = fraction;
    for (int l = 0; l < L; ++l)
      fixed_(l) = partition[static_cast<std::size_t>(l)] == "fixed" ? 1.0 : 0.0;
    rho_p_ = s.geom.soil_density;
    rho_d_ = s.geom.drill_density;
    share_.resize(L);
    scale_.resize(L);
    beta_.resize(L);
    acc_.resize(L);
    acc_drill_.resize(L);
    heat_.resize(L);
    to_drill_.resize(L);
  }

  // Drill contacts always book their power; particle pairs only for particle_particle.
  bool needs_contact_power() const override { return pp_on_.maxCoeff() > 0.0; }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    for (int l = 0; l < st.lanes; ++l)
      scale_(l) = std::max(0.0, 1.0 + drift_(l) * (ctx.sub_t0(l) + 0.5 * ctx.dt_sub(l)));
    share_ = ctx.fraction * on_ * scale_;
    acc_.setZero();
    acc_drill_.setZero();
    for (const auto& x : ctx.in.drill) {
      if (x.energy == 0.0) continue;
      const auto ep =
          (st.conductivity.row(x.particle) * rho_p_ * st.specific_heat.row(x.particle)).sqrt();
      const auto ed =
          (st.drill_conductivity.row(x.element) * rho_d_ * st.drill_specific_heat.row(x.element))
              .sqrt();
      beta_ = (fixed_ > 0.0).select(fixed_beta_, ed / (ed + ep));
      heat_ = x.energy * share_;
      to_drill_ = heat_ * beta_;
      ctx.d_drill_energy.row(x.element) += to_drill_;
      ctx.d_energy.row(x.particle) += heat_ - to_drill_;
      acc_ += heat_;
      acc_drill_ += to_drill_;
    }
    ctx.ledger.book(drill_line_, acc_);
    ctx.ledger.book(to_drill_line_, acc_drill_);
    if (pp_on_.maxCoeff() > 0.0) {
      share_ = ctx.fraction * pp_on_ * scale_;
      acc_.setZero();
      for (const auto& p : ctx.in.pairs) {
        if (p.energy == 0.0) continue;
        heat_ = (0.5 * p.energy) * share_;
        ctx.d_energy.row(p.i) += heat_;
        ctx.d_energy.row(p.j) += heat_;
        acc_ += heat_ + heat_;
      }
      ctx.ledger.book(pp_line_, acc_);
    }
  }

 private:
  int drill_line_, to_drill_line_, pp_line_;
  LaneRow on_, pp_on_, fixed_, fixed_beta_, drift_, scale_, share_, beta_, acc_, acc_drill_, heat_,
      to_drill_;
  double rho_p_ = 3000.0, rho_d_ = 7850.0;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(friction) {
  return std::make_unique<Friction>(setup);
}

}  // namespace icedrill::engine::heat
